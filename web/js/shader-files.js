// The shader files on disk (GET /api/shaders, /api/shaders/{path}) and which of them a preset's
// passes use: each stage file of the active techniques, followed by the files it #includes
// (read from the current text, edits included, recursively), each once.

import { getJSON, getText } from "./api.js";

const INCLUDE = /^\s*#\s*include\s+"([^"]+)"/gm;

export class ShaderCatalogue {
  constructor() {
    this.files = []; // [{path, kind}]
    this.disk = new Map(); // path -> Promise<string>
  }

  async loadList() {
    const { files } = await getJSON("/api/shaders");
    this.files = files;
    return files;
  }

  kindOf(path) {
    return this.files.find((f) => f.path === path)?.kind ?? (path.endsWith(".glsl") ? "include" : "stage");
  }

  /** The file as it is on disk (cached until a hot reload says it changed). */
  diskText(path) {
    // A file the list does not have (one made on the page, kept in the preset) is not asked
    // for: the 404 would only be noise in the console.
    if (this.files.length && !this.files.some((f) => f.path === path)) {
      return Promise.reject(new Error(`${path} is not on disk`));
    }
    if (!this.disk.has(path)) {
      const url = `/api/shaders/${path.split("/").map(encodeURIComponent).join("/")}`;
      const text = getText(url);
      text.catch(() => this.disk.delete(path));
      this.disk.set(path, text);
    }
    return this.disk.get(path);
  }

  invalidate(path) {
    this.disk.delete(path);
    // A file that changed on disk exists there now, even if it is new since the list was read.
    if (!this.files.some((f) => f.path === path)) this.files.push({ path, kind: this.kindOf(path) });
  }

  /** [{path, kind}] for these stage files, with includes after the file that first needs them.
   * `overrides` ({path: source}) is read before the disk, so an edited #include counts. */
  async programFiles(stageFiles, overrides = {}) {
    const out = [];
    const seen = new Set();
    const visit = async (path, depth) => {
      if (seen.has(path) || depth > 16) return;
      seen.add(path);
      out.push({ path, kind: this.kindOf(path) });
      let text = overrides[path];
      if (text === undefined) {
        try {
          text = await this.diskText(path);
        } catch {
          return; // a missing include shows up as the server's compile error instead
        }
      }
      for (const m of text.matchAll(INCLUDE)) await visit(m[1], depth + 1);
    };
    for (const path of stageFiles) await visit(path, 0);
    return out;
  }
}

/** Does any of these sources use u_time (not just declare it)? Then the preset is animated. */
export function usesTime(sources) {
  return sources.some((text) => {
    const code = text
      .replace(/\/\*[\s\S]*?\*\//g, "")
      .replace(/\/\/.*$/gm, "")
      .replace(/\buniform\s+float\s+u_time\s*;/g, "");
    return /\bu_time\b/.test(code);
  });
}
