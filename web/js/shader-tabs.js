// Keeps the editor's tabs and the preset's shader overrides in step: the tabs are the files the
// active techniques use (their stage files and what those #include), every file the preset
// overrides, and any file the person opened. An edit becomes preset.shaders[path] (or drops the
// override when the text is back to the file on disk); the user uniforms and "is it animated"
// are re-read from the current text after each change.

import { h } from "./dom.js";
import { usesTime } from "./shader-files.js";
import { userUniforms } from "./uniform-annotations.js";

export class ShaderTabs {
  constructor({ doc, editor, catalogue, techniques, openSelect, revertButton, onDerived }) {
    this.doc = doc;
    this.editor = editor;
    this.catalogue = catalogue;
    this.techniques = techniques; // Map name -> technique
    this.openSelect = openSelect;
    this.revertButton = revertButton;
    this.onDerived = onDerived; // ({uniforms, animated}) => void
    this.extra = new Set(); // files opened by hand
    this.generation = 0;
    this.files = [];
    this.derived = []; // the user uniforms of the text as it is now (derive())

    this.settled = Promise.resolve(); // resolves once every edit the editor emitted is in the doc
    editor.addEventListener("edit", (e) => {
      const done = this.edited(e.detail.path, e.detail.text).catch((err) => console.error(err));
      this.settled = Promise.all([this.settled, done]);
    });
    editor.addEventListener("select", () => this._revertState());
    editor.addEventListener("close", (e) => {
      this.extra.delete(e.detail.path);
      this.sync();
    });
    openSelect.addEventListener("change", () => {
      const path = openSelect.value;
      openSelect.value = "";
      if (!path) return;
      this.extra.add(path);
      this.sync().then(() => this.editor.select(path));
    });
    revertButton.addEventListener("click", () => this.revert(this.editor.active));
  }

  get overrides() {
    return this.doc.get(["shaders"]) || {};
  }

  /** Stage files of the preset's techniques, material first. */
  techniqueFiles() {
    const p = this.doc.preset;
    if (!p) return [];
    const entries = [p.material, ...(p.edges || []), ...(p.post || [])].filter(Boolean);
    return entries.flatMap((e) => this.techniques.get(e.technique)?.shader_files ?? []);
  }

  /** The file to show first: the material's own stage file (cel/cel.frag), not the vertex
   * shader every material shares. */
  preferredFile(own) {
    const materials = [...this.techniques.values()].filter((t) => t.kind === "material");
    const shared = own.filter((f) => materials.every((t) => t.shader_files.includes(f)));
    return own.find((f) => !shared.includes(f)) ?? own[0] ?? null;
  }

  /** Rebuild the tab list (a preset loaded, a technique switched, an #include edited). */
  async sync({ reset = false } = {}) {
    const generation = ++this.generation;
    const overrides = this.overrides;
    const own = this.techniqueFiles();
    const roots = [...new Set([...own, ...Object.keys(overrides), ...this.extra])];
    const files = await this.catalogue.programFiles(roots, overrides);
    const texts = await Promise.all(
      files.map((f) => (f.path in overrides ? overrides[f.path] : this.catalogue.diskText(f.path).catch(() => ""))),
    );
    if (generation !== this.generation) return; // a newer sync is on its way
    const ownSet = new Set(await this.catalogue.programFiles(own, overrides).then((l) => l.map((f) => f.path)));
    this.files = files;
    this.editor.setFiles(
      files.map((f, i) => ({
        path: f.path,
        kind: f.kind,
        text: texts[i],
        edited: f.path in overrides,
        closable: !ownSet.has(f.path) && !(f.path in overrides),
      })),
      this.preferredFile(own),
    );
    if (reset && this.preferredFile(own)) this.editor.select(this.preferredFile(own));
    this._fillOpenMenu();
    this._revertState();
    await this.derive();
  }

  /** The editor's text changed (debounced). */
  async edited(path, text) {
    const disk = await this.catalogue.diskText(path).catch(() => null);
    const shaders = { ...this.overrides };
    if (text === disk) delete shaders[path];
    else shaders[path] = text;
    this.doc.set(["shaders"], shaders, { origin: "editor" });
    this.editor.setEdited(path, path in shaders);
    this._revertState();
    // An edited #include line can change which files the program uses.
    const before = this.files.map((f) => f.path).join();
    const after = (await this.catalogue.programFiles(this.files.map((f) => f.path), shaders)).map((f) => f.path).join();
    if (before !== after) await this.sync();
    else await this.derive();
  }

  async revert(path) {
    if (!path || !(path in this.overrides)) return;
    const shaders = { ...this.overrides };
    delete shaders[path];
    this.doc.set(["shaders"], shaders, { origin: "editor" });
    await this.sync();
    this._dropUndeclaredUniforms();
  }

  /** After a revert: values of user uniforms that the dropped text declared and the saved
   * preset does not have go too, so reverting every edit leaves the preset saved. */
  _dropUndeclaredUniforms() {
    const current = this.doc.get(["uniforms"]);
    if (!current) return;
    const saved = this.doc.savedPreset?.uniforms || {};
    const declared = new Set(this.derived.map((u) => u.name));
    const keep = Object.fromEntries(Object.entries(current).filter(([name]) => declared.has(name) || name in saved));
    if (Object.keys(keep).length === Object.keys(current).length) return;
    const empty = Object.keys(keep).length === 0 && !(this.doc.savedPreset && "uniforms" in this.doc.savedPreset);
    this.doc.set(["uniforms"], empty ? undefined : keep, { origin: "uniforms", structural: true });
  }

  /** A file changed on disk (hot reload): refresh it where it is shown and not edited. */
  async reloadFromDisk(path) {
    this.catalogue.invalidate(path);
    if (!this.editor.has(path) || path in this.overrides) return false;
    const text = await this.catalogue.diskText(path);
    this.editor.setText(path, text);
    await this.derive();
    return true;
  }

  /** User uniforms and animation, from the text as it is now; missing uniform values get their
   * defaults written into the preset (so the first frame uses the annotated default, not 0). */
  async derive() {
    const current = {};
    const disk = {};
    for (const f of this.files) {
      current[f.path] = this.editor.getText(f.path) ?? "";
      disk[f.path] = await this.catalogue.diskText(f.path).catch(() => "");
    }
    const uniforms = userUniforms(current, disk);
    this.derived = uniforms;
    const animated = usesTime(Object.values(current));
    this.onDerived({ uniforms, animated });
  }

  _fillOpenMenu() {
    const open = new Set(this.files.map((f) => f.path));
    const options = this.catalogue.files
      .filter((f) => !open.has(f.path))
      .map((f) => h("option", { value: f.path }, f.path));
    this.openSelect.replaceChildren(h("option", { value: "" }, "+ file"), ...options);
    this.openSelect.disabled = options.length === 0;
  }

  _revertState() {
    this.revertButton.disabled = !(this.editor.active && this.editor.active in this.overrides);
  }
}
