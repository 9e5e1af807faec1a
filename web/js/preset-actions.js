// Open, save, save as, duplicate and delete presets, with the questions a careful tool asks:
// unsaved edits are never dropped without a yes, delete is confirmed, overwriting another
// preset is confirmed. The URL's fragment names the open preset (#cel-two-tone-teapot).

import { ApiError, deletePreset, getJSON, putPreset, tokenMissing } from "./api.js";
import { askName, confirmDialog, toast } from "./dialogs.js";
import { canonical } from "./dom.js";

const NAME_RE = /^[A-Za-z0-9][A-Za-z0-9_-]{0,63}$/;

export class PresetActions {
  constructor({ doc, browser, editor, beforeOpen, settle }) {
    this.doc = doc;
    this.settle = settle || (async () => editor.flush()); // pending editor text into the doc
    this.browser = browser;
    this.editor = editor;
    this.beforeOpen = beforeOpen || (() => {});
    this.busy = false;
    // The list is fetched from several places at once (the file watcher's messages, a delete, a
    // save): only a listing newer than the one shown is shown, and names this page is deleting
    // stay out of any listing asked for before the deletion was done (a stale list
    // put a deleted preset back, and its thumbnail was asked for: a 404).
    this.listAsked = 0; // listings asked for
    this.listShown = 0; // the newest shown
    this.gone = new Map(); // name -> listings asked for by the time its file was removed
    this.deleted = new Set(); // every name this page deleted (not someone else, on disk)
  }

  async refreshList() {
    const ask = ++this.listAsked;
    const listing = await getJSON("/api/presets");
    if (ask < this.listShown) return; // a newer listing is up already
    this.listShown = ask;
    for (const [name, since] of this.gone) if (ask > since) this.gone.delete(name); // asked after
    this.browser.setPresets({ ...listing, presets: listing.presets.filter((p) => !this.gone.has(p.name)) });
    this.browser.select(this.doc.name);
  }

  /** Is `name` a preset on disk, as far as the newest listing says (and not being deleted)? */
  listed(name) {
    return !this.gone.has(name) && this.browser.has(name);
  }

  /** Did this page delete `name` (its own deletion, not one made on disk by someone else)? */
  deletedHere(name) {
    return this.deleted.has(name);
  }

  /** Open a preset by name; asks first when there are unsaved edits. Returns true if opened. */
  async open(name, { force = false } = {}) {
    if (name === this.doc.name && !force) return true;
    await this.settle();
    if (!force && this.doc.dirty) {
      const ok = await confirmDialog({
        title: "Discard unsaved changes?",
        text: `“${this.doc.name}” has unsaved changes. Open “${name}” and lose them?`,
        ok: "Discard and open",
      });
      if (!ok) {
        setHash(this.doc.name);
        return false;
      }
    }
    let preset;
    try {
      preset = await getJSON(`/api/presets/${encodeURIComponent(name)}`);
    } catch (err) {
      toast(`Could not open ${name}: ${err.message}`, "error");
      setHash(this.doc.name);
      return false;
    }
    this.beforeOpen();
    this.doc.load(preset);
    this.browser.select(name);
    setHash(name);
    return true;
  }

  async save() {
    if (!this.doc.preset) return;
    await this.settle();
    await this._put(this.doc.name, { open: false });
  }

  async saveAs() {
    if (!this.doc.preset) return;
    await this.settle();
    const name = await askName({
      title: "Save as",
      value: this.freeName(`${this.doc.name}-copy`),
      validate: (n) => (NAME_RE.test(n) ? "" : "letters, digits, '_' or '-', not starting with '_' or '-'"),
    });
    if (!name) return;
    if (name !== this.doc.name && this.browser.has(name)) {
      const ok = await confirmDialog({ title: "Replace preset?", text: `A preset named “${name}” exists. Replace it?`, ok: "Replace" });
      if (!ok) return;
    }
    await this._put(name, { open: true });
  }

  /** The current state, edits included, as a new preset with a free name; then open it. */
  async duplicate() {
    if (!this.doc.preset) return;
    await this.settle();
    await this._put(this.freeName(`${this.doc.name}-copy`), { open: true });
  }

  async remove() {
    const name = this.doc.name;
    if (!name) return;
    const ok = await confirmDialog({
      title: "Delete preset?",
      text: `Delete “${name}”? This removes presets/${name}.json from disk.`,
      ok: "Delete",
    });
    if (!ok) return;
    const neighbour = this.browser.neighbour(name); // the one beside it, not the first of all
    // Gone from here on: a listing asked for before the file is removed must not bring it back.
    this.gone.set(name, Infinity);
    this.deleted.add(name);
    try {
      await deletePreset(name);
    } catch (err) {
      this.gone.delete(name);
      this.deleted.delete(name);
      toast(`Delete failed: ${err.message}`, "error");
      return;
    }
    this.gone.set(name, this.listAsked); // the listings asked for from now on do not hold it
    toast(`Deleted ${name}`, "ok");
    await this.refreshList();
    const next = this.browser.has(neighbour) ? neighbour : this.browser.presets[0]?.name;
    if (next) await this.open(next, { force: true });
  }

  freeName(base) {
    const stem = base.slice(0, 58);
    if (!this.browser.has(stem)) return stem;
    for (let i = 2; ; i++) if (!this.browser.has(`${stem}-${i}`)) return `${stem}-${i}`;
  }

  async _put(name, { open }) {
    if (this.busy) return;
    if (tokenMissing) {
      toast("This page has no write token (open it from the server, not a file)", "error");
      return;
    }
    this.busy = true;
    try {
      const body = { ...this.doc.preset, name };
      const { preset } = await putPreset(name, body);
      this.gone.delete(name); // saved again under a name deleted before: it is back
      this.deleted.delete(name);
      if (open || canonical(preset) !== canonical(body)) {
        // A new name, or the server normalised something (defaults filled in): reload from it.
        this.beforeOpen();
        this.doc.load(preset);
      } else {
        this.doc.markSaved(preset);
      }
      setHash(name);
      toast(`Saved ${name}`, "ok");
      await this.refreshList();
      this.browser.refreshThumbnails();
    } catch (err) {
      const text = err instanceof ApiError ? err.message : String(err);
      toast(`Save failed:\n${text}`, "error");
    } finally {
      this.busy = false;
    }
  }
}

export function setHash(name) {
  const hash = `#${encodeURIComponent(name)}`;
  if (location.hash !== hash) history.replaceState(null, "", hash);
}

export function hashName() {
  try {
    return decodeURIComponent(location.hash.slice(1));
  } catch {
    return "";
  }
}
