// The visible history and its keys: ↶ ↷ buttons and a History menu in the top bar (each step
// says what it changed; clicking one goes back or forward to the state after it), Ctrl/⌘ Z
// undo, Ctrl/⌘ Shift Z and Ctrl Y redo anywhere on the page except inside the GLSL editor
// (which keeps its own undo) and the name dialogs. The keys are taken before the browser sees
// them, so a focused number field never runs its own text undo.

import { h } from "./dom.js";

export class HistoryPanel {
  /** @param history EditHistory; @param host where the buttons go (the top bar) */
  constructor({ history, host, after = null }) {
    this.history = history;
    this.undoButton = h("button", { class: "icon", id: "btn-undo", title: "Undo (Ctrl+Z)", "aria-label": "undo", disabled: true }, "↶");
    this.redoButton = h("button", { class: "icon", id: "btn-redo", title: "Redo (Ctrl+Shift+Z, Ctrl+Y)", "aria-label": "redo", disabled: true }, "↷");
    this.menuButton = h("button", { id: "btn-history", title: "Edit history: click a step to go back to it", "aria-haspopup": "true", "aria-expanded": "false", "aria-controls": "history-panel" }, "History");
    this.list = h("ol", { class: "history-list" });
    this.panel = h("div", { id: "history-panel", class: "history-panel", role: "dialog", "aria-label": "edit history", hidden: true },
      h("div", { class: "history-head dim" }, "History: click a step to go back to it"), this.list);
    const bar = h("div", { class: "toolbar history-bar", role: "toolbar", "aria-label": "history" },
      this.undoButton, this.redoButton, this.menuButton);
    if (after) after.after(bar);
    else host.append(bar);
    document.body.append(this.panel);

    this.undoButton.addEventListener("click", () => this.undo());
    this.redoButton.addEventListener("click", () => this.redo());
    this.menuButton.addEventListener("click", () => this.toggle());
    document.addEventListener("pointerdown", (e) => {
      if (!this.panel.hidden && !this.panel.contains(e.target) && e.target !== this.menuButton) this.toggle(false);
    });
    document.addEventListener("keydown", (e) => {
      if (e.key === "Escape" && !this.panel.hidden) {
        this.toggle(false);
        this.menuButton.focus();
        e.preventDefault();
      }
    });
    window.addEventListener("keydown", (e) => this._keys(e), true);
    history.addEventListener("change", () => this.render());
    this.render();
  }

  undo() {
    keepFocus(() => this.history.undo());
  }

  redo() {
    keepFocus(() => this.history.redo());
  }

  toggle(show = this.panel.hidden) {
    this.panel.hidden = !show;
    this.menuButton.setAttribute("aria-expanded", String(show));
    if (!show) return;
    const box = this.menuButton.getBoundingClientRect();
    Object.assign(this.panel.style, { left: `${Math.max(4, box.left)}px`, top: `${box.bottom + 4}px` });
    this.render();
    this.list.querySelector('[aria-current="step"]')?.focus();
  }

  render() {
    const { steps, index } = this.history;
    // Every slider step of a drag comes here: only what differs is set (no restyle per frame).
    const put = (el, key, value) => el[key] !== value && (el[key] = value);
    put(this.undoButton, "disabled", !this.history.canUndo);
    put(this.redoButton, "disabled", !this.history.canRedo);
    put(this.undoButton, "title", this.history.canUndo ? `Undo ${steps[index - 1].label} (Ctrl+Z)` : "Undo (Ctrl+Z)");
    put(this.redoButton, "title", this.history.canRedo ? `Redo ${steps[index].label} (Ctrl+Shift+Z)` : "Redo (Ctrl+Shift+Z)");
    put(this.menuButton, "title", `Edit history: ${index} of ${steps.length} steps applied; click a step to go back to it`);
    if (this.panel.hidden) return;
    const item = (count, label) => {
      const state = count === index ? "current" : count > index ? "undone" : "done";
      const b = h("button", {
        class: `history-step ${state}`,
        "aria-current": count === index ? "step" : undefined,
        title: count === index ? "The state now" : count > index ? "Redo up to here" : "Go back to here",
        onclick: () => this.history.jump(count),
      }, h("span", { class: "history-n dim" }, String(count)), label);
      return h("li", {}, b);
    };
    this.list.replaceChildren(
      item(0, `opened ${this.history.openedAs || "preset"}`),
      ...steps.map((s, i) => item(i + 1, s.label)),
    );
    const current = this.list.querySelector('[aria-current="step"]');
    current?.scrollIntoView({ block: "nearest" });
    // A click on a step re-renders the list: the focus stays in it, on the step now current.
    if (!this.panel.contains(document.activeElement) && document.activeElement === document.body) current?.focus();
  }

  _keys(e) {
    if (!(e.ctrlKey || e.metaKey) || e.altKey) return;
    const key = e.key.toLowerCase();
    const redo = (key === "z" && e.shiftKey) || (key === "y" && !e.shiftKey);
    const undo = key === "z" && !e.shiftKey;
    if (!undo && !redo) return;
    // The editor and the modal dialogs (a preset name being typed) keep their own text undo.
    if (e.target instanceof Element && e.target.closest(".cm-editor, dialog")) return;
    e.preventDefault();
    e.stopPropagation();
    if (undo) this.undo();
    else this.redo();
  }
}

/** Run an undo or redo with the focused field blurred first: a text field being typed in
 * commits on change (blur), and the controls leave a focused field's value alone. The focus
 * comes back once the controls show the restored value (two frames: the refresh runs in one). */
function keepFocus(action) {
  const el = document.activeElement;
  const field = el instanceof HTMLElement && el.matches("input, textarea, select") && !el.closest("dialog") ? el : null;
  field?.blur();
  action();
  if (field) requestAnimationFrame(() => requestAnimationFrame(() => field.isConnected && field.focus({ preventScroll: true })));
}
