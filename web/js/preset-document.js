// The open preset as the page edits it: one JSON object that every control, the camera, the
// editor and the stream read and write by path, plus the saved copy it is compared with for the
// dirty marker. Events: "load" (a different preset or a reload), "change" (detail: {path,
// structural, origin}); structural changes (a technique switched, a list item added) tell the
// controls to rebuild rather than update in place.

import { canonical, clone } from "./dom.js";

export class PresetDocument extends EventTarget {
  constructor() {
    super();
    this.preset = null;
    this.savedText = "null";
    this.savedPreset = null;
    this._dirty = false;
  }

  get name() {
    return this.preset?.name ?? "";
  }

  get dirty() {
    return this._dirty;
  }

  /** Replace the whole document (a preset opened or reloaded from disk) and call it saved. */
  load(preset) {
    this.preset = clone(preset);
    this.markSaved(preset);
    this.dispatchEvent(new CustomEvent("load", { detail: { preset: this.preset } }));
  }

  /** The server's copy after a save: it is now both current and saved. */
  markSaved(preset) {
    this.savedPreset = clone(preset);
    this.savedText = canonical(preset);
    if (this.preset && canonical(this.preset) !== this.savedText) this.preset = clone(preset);
    this._setDirty(false);
  }

  /** The saved copy is gone (its file was deleted on disk): everything is unsaved now. */
  markUnsaved() {
    this.savedPreset = null;
    this.savedText = "null";
    this._setDirty(Boolean(this.preset));
  }

  get(path) {
    let node = this.preset;
    for (const key of path) {
      if (node === null || node === undefined) return undefined;
      node = node[key];
    }
    return node;
  }

  /** Set one value; `undefined` deletes the key (the server then uses its default). */
  set(path, value, { structural = false, origin = "" } = {}) {
    if (!path.length) throw new Error("set() needs a path");
    let node = this.preset;
    for (let i = 0; i < path.length - 1; i++) {
      const key = path[i];
      if (node[key] === null || typeof node[key] !== "object") {
        node[key] = typeof path[i + 1] === "number" ? [] : {};
      }
      node = node[key];
    }
    const last = path[path.length - 1];
    if (value === undefined) {
      if (Array.isArray(node)) node.splice(last, 1);
      else delete node[last];
    } else {
      node[last] = value;
    }
    this._setDirty(canonical(this.preset) !== this.savedText);
    this.dispatchEvent(new CustomEvent("change", { detail: { path, structural, origin } }));
  }

  _setDirty(dirty) {
    if (dirty === this._dirty) return;
    this._dirty = dirty;
    this.dispatchEvent(new CustomEvent("dirty", { detail: { dirty } }));
  }
}
