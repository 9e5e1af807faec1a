// The GLSL editor: one CodeMirror view per shader file, shown as tabs. Each tab keeps its own
// undo history and diagnostics. Typing emits "edit" {path, text} after a short pause (the page
// turns it into a preset.shaders override and a new frame); compile errors come back as
// diagnostics on the right line of the right tab.
//
// Events: "edit" {path, text}, "select" {path}, "close" {path}.

import {
  EditorState,
  EditorView,
  HighlightStyle,
  autocompletion,
  bracketMatching,
  closeBrackets,
  closeBracketsKeymap,
  completionKeymap,
  crosshairCursor,
  defaultKeymap,
  drawSelection,
  dropCursor,
  foldGutter,
  foldKeymap,
  highlightActiveLine,
  highlightActiveLineGutter,
  highlightSelectionMatches,
  highlightSpecialChars,
  history,
  historyKeymap,
  indentOnInput,
  indentUnit,
  indentWithTab,
  keymap,
  lineNumbers,
  lintGutter,
  oneDarkHighlightStyle,
  oneDarkTheme,
  rectangularSelection,
  searchKeymap,
  setDiagnostics,
  syntaxHighlighting,
  tags,
} from "/vendor/codemirror.js";
import { h } from "./dom.js";
import { glsl } from "./glsl-language.js";

const EDIT_DEBOUNCE_MS = 250;


// oneDark's highlighting with a lighter comment grey: its own is under 4.5:1 (axe colour-contrast).
const HIGHLIGHT = HighlightStyle.define([
  ...oneDarkHighlightStyle.specs.filter((spec) => ![spec.tag].flat().includes(tags.comment)),
  { tag: tags.comment, color: "#9aa3b2", fontStyle: "italic" },
]);

export class ShaderEditor extends EventTarget {
  constructor({ tabsEl, editorsEl, infoEl }) {
    super();
    this.tabsEl = tabsEl;
    this.editorsEl = editorsEl;
    this.infoEl = infoEl;
    this.tabs = new Map(); // path -> {path, kind, view, host, tab, edited, errors, closable}
    this.active = null;
    this.silent = false;
    this.pending = new Set();
    this.timer = 0;
    this.empty = h("div", { class: "empty" }, "No shader files for this preset.");
    editorsEl.append(this.empty);
  }

  /** Show exactly these files, in this order: [{path, kind, text, edited, closable}];
   * `preferred` is the tab to show when the current one goes away. */
  setFiles(files, preferred = null) {
    const wanted = new Set(files.map((f) => f.path));
    for (const path of [...this.tabs.keys()]) if (!wanted.has(path)) this._remove(path);
    for (const file of files) {
      const tab = this.tabs.get(file.path) || this._create(file);
      tab.kind = file.kind;
      tab.closable = Boolean(file.closable);
      this.setText(file.path, file.text);
      this.setEdited(file.path, Boolean(file.edited));
      this.tabsEl.append(tab.tab); // re-append keeps the requested order
    }
    this.empty.hidden = files.length > 0;
    if (!this.tabs.has(this.active)) this.select(this.tabs.has(preferred) ? preferred : files[0]?.path ?? null);
    else this._info();
  }

  has(path) {
    return this.tabs.has(path);
  }

  getText(path) {
    return this.tabs.get(path)?.view.state.doc.toString();
  }

  /** Replace a file's text without it counting as an edit (a load, a revert, a hot reload). */
  setText(path, text) {
    const tab = this.tabs.get(path);
    if (!tab || text === undefined || tab.view.state.doc.toString() === text) return;
    this.pending.delete(path);
    this.silent = true;
    try {
      tab.view.dispatch({ changes: { from: 0, to: tab.view.state.doc.length, insert: text } });
    } finally {
      this.silent = false;
    }
  }

  setEdited(path, edited) {
    const tab = this.tabs.get(path);
    if (!tab) return;
    tab.edited = edited;
    tab.badgeEdited.hidden = !edited;
    if (path === this.active) this._info();
  }

  select(path) {
    this.active = path;
    for (const tab of this.tabs.values()) {
      const on = tab.path === path;
      tab.host.hidden = !on;
      tab.tab.setAttribute("aria-selected", String(on));
      tab.tab.tabIndex = on ? 0 : -1;
    }
    const tab = this.tabs.get(path);
    if (tab) {
      tab.view.requestMeasure();
      tab.tab.scrollIntoView({ block: "nearest", inline: "nearest" });
    }
    this._info();
    this.dispatchEvent(new CustomEvent("select", { detail: { path } }));
  }

  /** errors: [{file, line, column, message, severity}] from the server; others are cleared. */
  setErrors(errors) {
    const byFile = new Map();
    for (const e of errors) {
      if (!byFile.has(e.file)) byFile.set(e.file, []);
      byFile.get(e.file).push(e);
    }
    for (const tab of this.tabs.values()) {
      const list = byFile.get(tab.path) || [];
      tab.errors = list;
      const doc = tab.view.state.doc;
      const diagnostics = list.map((e) => {
        const line = doc.line(Math.min(Math.max(1, e.line || 1), doc.lines));
        const col = Math.max(0, (e.column || 1) - 1);
        const from = col > 0 && col < line.length ? line.from + col : line.from;
        return {
          from,
          to: Math.max(line.to, from),
          severity: e.severity === "warning" ? "warning" : "error",
          message: e.message,
          source: e.stage ? `${e.stage} shader` : "GLSL",
        };
      });
      tab.view.dispatch(setDiagnostics(tab.view.state, diagnostics));
      tab.badgeError.hidden = !list.some((e) => e.severity !== "warning");
    }
  }

  /** Show a file and put the cursor on a line (from an error message). */
  jump(path, line) {
    const tab = this.tabs.get(path);
    if (!tab) return;
    this.select(path);
    const doc = tab.view.state.doc;
    const target = doc.line(Math.min(Math.max(1, line || 1), doc.lines));
    tab.view.dispatch({ selection: { anchor: target.from }, scrollIntoView: true });
    tab.view.focus();
  }

  /** Emit pending edits now (before a save, so that the last keystrokes are in it). */
  flush() {
    clearTimeout(this.timer);
    const paths = [...this.pending];
    this.pending.clear();
    for (const path of paths) {
      const text = this.getText(path);
      if (text !== undefined) this.dispatchEvent(new CustomEvent("edit", { detail: { path, text } }));
    }
  }

  _create(file) {
    const host = h("div", { class: "cm-host", hidden: true, dataset: { path: file.path } });
    const view = new EditorView({
      parent: host,
      state: EditorState.create({ doc: file.text || "", extensions: this._extensions(file.path) }),
    });
    const badgeEdited = h("span", { class: "badge edited", title: "Edited: carried by the preset", hidden: true }, "●");
    const badgeError = h("span", { class: "badge error", title: "Does not compile", hidden: true }, "▲");
    const close = h("span", { class: "close", title: "Close tab", role: "button", "aria-label": "close tab" }, "×");
    const tab = h(
      "button",
      {
        class: `tab${file.kind === "include" ? " include" : ""}`,
        role: "tab",
        title: file.path,
        dataset: { path: file.path },
        onclick: (e) => {
          if (e.target === close) this.dispatchEvent(new CustomEvent("close", { detail: { path: file.path } }));
          else this.select(file.path);
        },
      },
      file.path.split("/").pop(),
      badgeEdited,
      badgeError,
      file.closable ? close : null,
    );
    tab.addEventListener("keydown", (e) => this._tabKeys(e, file.path));
    this.editorsEl.append(host);
    const entry = { path: file.path, kind: file.kind, view, host, tab, badgeEdited, badgeError, edited: false, errors: [], closable: file.closable };
    this.tabs.set(file.path, entry);
    return entry;
  }

  _remove(path) {
    const tab = this.tabs.get(path);
    tab.view.destroy();
    tab.host.remove();
    tab.tab.remove();
    this.tabs.delete(path);
    this.pending.delete(path);
  }

  _extensions(path) {
    return [
      lineNumbers(),
      highlightActiveLineGutter(),
      highlightSpecialChars(),
      history(),
      foldGutter(),
      drawSelection(),
      dropCursor(),
      EditorState.allowMultipleSelections.of(true),
      EditorState.tabSize.of(4),
      indentUnit.of("    "),
      indentOnInput(),
      bracketMatching(),
      closeBrackets(),
      autocompletion(),
      rectangularSelection(),
      crosshairCursor(),
      highlightActiveLine(),
      highlightSelectionMatches(),
      lintGutter(),
      keymap.of([
        ...closeBracketsKeymap,
        ...defaultKeymap,
        ...searchKeymap,
        ...historyKeymap,
        ...foldKeymap,
        ...completionKeymap,
        indentWithTab,
      ]),
      glsl(),
      // Before oneDark's theme so that it wins (earlier extensions take precedence): a background
      // on which every oneDark colour reads at 4.5:1 or better, and lighter line numbers.
      EditorView.theme({ "&": { backgroundColor: "#1b1e23" }, ".cm-gutters": { backgroundColor: "#17191d", color: "#9aa3b2" } }),
      oneDarkTheme,
      syntaxHighlighting(HIGHLIGHT),
      // The text area's accessible name (a screen reader says which file it is in), and how to
      // leave it: Tab indents here.
      EditorView.contentAttributes.of({
        "aria-label": `GLSL source: ${path}`,
        "aria-description": "Tab indents; Esc then Tab leaves the editor",
        tabindex: "0", // so that checkers see the scrolling region's content as focusable
      }),
      EditorView.updateListener.of((update) => {
        if (update.docChanged && !this.silent) this._queue(path);
      }),
    ];
  }

  _queue(path) {
    this.pending.add(path);
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.flush(), EDIT_DEBOUNCE_MS);
  }

  _tabKeys(event, path) {
    const order = [...this.tabsEl.children].map((el) => el.dataset.path);
    const i = order.indexOf(path);
    const next = event.key === "ArrowRight" ? order[i + 1] : event.key === "ArrowLeft" ? order[i - 1] : null;
    if (next) {
      this.select(next);
      this.tabs.get(next).tab.focus();
      event.preventDefault();
    } else if (event.key === "Enter" || event.key === "ArrowDown") {
      this.tabs.get(path)?.view.focus();
      event.preventDefault();
    }
  }

  _info() {
    const tab = this.tabs.get(this.active);
    if (!tab) {
      this.infoEl.textContent = "";
      return;
    }
    const parts = [tab.path, tab.kind === "include" ? "include: shared by every program that includes it" : "stage"];
    if (tab.edited) parts.push("edited (an override in this preset)");
    this.infoEl.textContent = parts.join(" · ");
  }
}
