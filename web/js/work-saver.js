// Work is not lost: the unsaved state of the open preset (parameters, camera, shader text, the
// editor's last keystrokes not yet sent) is kept in this browser's localStorage under the
// preset's name, written a moment after each edit and at once when the page goes away. Opening
// that preset again (a reload, a crash, another day) offers it back: Restore or Discard. A save,
// or edits undone back to the saved file, clears it; so does opening another preset after the
// question "Discard unsaved changes?" was answered yes.

import { canonical, clone, h } from "./dom.js";

const PREFIX = "toonlab.unsaved.";
const WRITE_MS = 200;

export class WorkSaver {
  /** @param editor ShaderEditor (its pending, not yet sent texts are part of the work) */
  constructor({ doc, editor }) {
    this.doc = doc;
    this.editor = editor;
    this.name = ""; // the preset the stored draft belongs to
    this.offering = false; // a Restore / Discard question is open: do not overwrite the draft
    this.timer = 0;
    this.dialog = null;
    doc.addEventListener("change", () => this._schedule());
    // After a save (or an undo back to the saved state) there is nothing to keep. Checked in a
    // microtask: a load also turns the dirty flag off, and its draft must be offered, not lost.
    doc.addEventListener("dirty", () => queueMicrotask(() => !this.doc.dirty && this.writeNow()));
    doc.addEventListener("load", () => this._loaded());
    const flush = () => this.writeNow();
    window.addEventListener("pagehide", flush);
    window.addEventListener("beforeunload", flush);
    document.addEventListener("visibilitychange", () => document.visibilityState === "hidden" && flush());
  }

  static key(name) {
    return PREFIX + name;
  }

  /** The stored draft of a preset, or null. */
  static read(name) {
    try {
      const draft = JSON.parse(localStorage.getItem(WorkSaver.key(name)) || "null");
      return draft && typeof draft === "object" && draft.preset && typeof draft.preset === "object" ? draft : null;
    } catch {
      return null;
    }
  }

  _schedule() {
    if (this.offering) return;
    clearTimeout(this.timer);
    this.timer = setTimeout(() => this.writeNow(), WRITE_MS);
  }

  /** Store the current work now (or drop the draft when there is none). */
  writeNow() {
    clearTimeout(this.timer);
    if (this.offering || !this.doc.preset || !this.name) return;
    const pending = [...(this.editor.pending || [])];
    const key = WorkSaver.key(this.name);
    if (!this.doc.dirty && !pending.length) {
      localStorage.removeItem(key);
      return;
    }
    const preset = clone(this.doc.preset);
    // Keystrokes still inside the editor's debounce: the preset does not carry them yet.
    for (const path of pending) {
      const text = this.editor.getText(path);
      if (text !== undefined) preset.shaders = { ...(preset.shaders || {}), [path]: text };
    }
    try {
      localStorage.setItem(key, JSON.stringify({ preset, base: this.doc.savedText, at: Date.now() }));
    } catch (err) {
      console.warn("toonlab: could not keep unsaved edits in localStorage", err);
    }
  }

  _loaded() {
    clearTimeout(this.timer);
    const previous = this.name;
    this.name = this.doc.name;
    // Another preset opened: the edits of the one before were saved under another name, or the
    // person chose to discard them when asked.
    if (previous && previous !== this.name) localStorage.removeItem(WorkSaver.key(previous));
    if (this.dialog?.open) this.dialog.close("later");
    const draft = WorkSaver.read(this.name);
    if (!draft) return;
    if (draft.preset.name !== this.name || canonical(draft.preset) === canonical(this.doc.preset)) {
      localStorage.removeItem(WorkSaver.key(this.name));
      return;
    }
    this.offering = true;
    this._ask(draft).then((answer) => {
      this.offering = false;
      if (this.doc.name !== draft.preset.name) return; // another preset opened meanwhile
      if (answer === "restore") this.restore(draft.preset);
      else if (answer === "discard") localStorage.removeItem(WorkSaver.key(this.name));
      // "later" (Esc): the draft stays until the next edit replaces it.
    });
  }

  /** Put the stored state into the document: one undoable step, the saved copy unchanged. */
  restore(preset) {
    const keys = new Set([...Object.keys(this.doc.preset), ...Object.keys(preset)]);
    keys.delete("name");
    for (const key of keys) {
      if (canonical(this.doc.preset[key]) === canonical(preset[key])) continue;
      this.doc.set([key], clone(preset[key]), { structural: true, origin: "restore" });
    }
    this.writeNow();
  }

  _ask(draft) {
    if (!this.dialog) {
      this.dialog = h("dialog", { id: "dlg-restore", "aria-labelledby": "dlg-restore-title" },
        h("form", { method: "dialog" },
          h("h3", { id: "dlg-restore-title" }, "Restore unsaved edits?"),
          h("p", { id: "dlg-restore-text" }),
          h("menu", {},
            h("button", { value: "discard", id: "dlg-restore-discard", class: "danger" }, "Discard"),
            h("button", { value: "restore", id: "dlg-restore-ok", class: "primary" }, "Restore"))));
      document.body.append(this.dialog);
    }
    const when = new Date(draft.at || Date.now()).toLocaleString();
    const what = changedAreas(this.doc.preset, draft.preset);
    const moved = draft.base && draft.base !== this.doc.savedText ? " The file has changed on disk since." : "";
    this.dialog.querySelector("#dlg-restore-text").textContent =
      `“${draft.preset.name}” has edits that were not saved (${what}), kept in this browser on ${when}.${moved}`;
    return new Promise((resolve) => {
      this.dialog.onclose = () => resolve(this.dialog.returnValue || "later");
      this.dialog.returnValue = "";
      this.dialog.showModal();
      this.dialog.querySelector("#dlg-restore-ok").focus();
    });
  }
}

/** "parameters, camera, shader text": which parts of the preset a draft changes. */
export function changedAreas(saved, draft) {
  const areas = [];
  const differs = (a, b) => canonical(a) !== canonical(b);
  const add = (label) => areas.includes(label) || areas.push(label);
  for (const key of new Set([...Object.keys(saved || {}), ...Object.keys(draft || {})])) {
    if (key === "name" || !differs(saved?.[key], draft?.[key])) continue;
    if (key === "shaders") add("shader text");
    else if (key === "scene") {
      const a = saved?.scene || {};
      const b = draft?.scene || {};
      if (differs(a.camera, b.camera)) add("camera");
      if (differs(a.lights, b.lights)) add("light");
      if (Object.keys({ ...a, ...b }).some((k) => !["camera", "lights"].includes(k) && differs(a[k], b[k]))) add("scene");
    } else if (["material", "edges", "post", "uniforms"].includes(key)) add("parameters");
    else add(key);
  }
  return areas.join(", ") || "no visible change";
}
