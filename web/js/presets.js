// The preset browser: the list of preset files with thumbnails (the server's renders), a filter,
// and the selection. Picking one emits "pick" {name}; what happens then (unsaved-edit warning,
// loading) is main.js's business.

import { h } from "./dom.js";

export class PresetBrowser extends EventTarget {
  constructor({ list, filter, broken }) {
    super();
    this.list = list;
    this.filter = filter;
    this.broken = broken;
    this.presets = [];
    this.current = "";
    this.thumbs = false;
    this.version = Date.now(); // bumps thumbnail URLs after a save changes a preset
    filter.addEventListener("input", () => this._render());
    list.addEventListener("keydown", (e) => this._keys(e));
  }

  setPresets({ presets, broken }) {
    this.presets = presets;
    const bad = Object.entries(broken || {});
    this.broken.hidden = bad.length === 0;
    this.broken.textContent = bad.length
      ? `Not shown, the file does not validate: ${bad.map(([name]) => name).join(", ")}`
      : "";
    this._render();
  }

  has(name) {
    return this.presets.some((p) => p.name === name);
  }

  select(name) {
    this.current = name;
    for (const li of this.list.children) {
      const on = li.dataset.name === name;
      li.setAttribute("aria-selected", String(on));
      li.tabIndex = on ? 0 : -1;
      if (on) li.scrollIntoView({ block: "nearest" });
    }
  }

  /** Start loading thumbnails (after the first live frame, so they do not delay it). */
  showThumbnails() {
    this.thumbs = true;
    for (const img of this.list.querySelectorAll("img[data-src]")) img.src = img.dataset.src;
  }

  refreshThumbnails() {
    this.version = Date.now();
    this._render();
  }

  _render() {
    const needle = this.filter.value.trim().toLowerCase();
    // Every preset the server lists is shown, whatever its method (material, edges, post).
    const shown = this.presets.filter((p) =>
      !needle || `${p.name} ${p.technique} ${passes(p)} ${p.mesh} ${p.description}`.toLowerCase().includes(needle),
    );
    this.list.replaceChildren(
      ...shown.map((p) => {
        const src = `${p.image}?v=${this.version}`;
        return h(
          "li",
          {
            role: "option",
            dataset: { name: p.name },
            title: p.description || p.name,
            "aria-selected": String(p.name === this.current),
            tabIndex: p.name === this.current ? 0 : -1,
            onclick: () => this._pick(p.name),
          },
          h("img", { alt: "", loading: "lazy", dataset: { src }, src: this.thumbs ? src : undefined }),
          h("span", { class: "pname" }, p.name),
          h("span", { class: "pmeta" }, [p.technique, passes(p), p.mesh.replace(/^builtin:/, "")].filter(Boolean).join(" · ")),
        );
      }),
    );
  }

  _pick(name) {
    this.dispatchEvent(new CustomEvent("pick", { detail: { name } }));
  }

  _keys(e) {
    const items = [...this.list.children];
    const i = items.indexOf(document.activeElement);
    if (e.key === "ArrowDown" || e.key === "ArrowUp") {
      const next = items[Math.max(0, Math.min(items.length - 1, i + (e.key === "ArrowDown" ? 1 : -1)))];
      next?.focus();
      e.preventDefault();
    } else if (e.key === "Enter" && i >= 0) {
      this._pick(items[i].dataset.name);
      e.preventDefault();
    }
  }
}

/** The preset's edge and post techniques, when the listing names them (`edges`, `post`: names
 * or entries), as "sobel + explicit_edges". */
function passes(p) {
  const names = [...(p.edges || []), ...(p.post || [])].map((e) => (typeof e === "string" ? e : e?.technique));
  return names.filter(Boolean).join(" + ");
}
