// The preset browser: the list of preset files with thumbnails (the server's renders), a filter,
// and the selection, grouped (by the material's technique; presets that add edge or post passes
// under "edges" and "post"), each group collapsible (remembered per browser); typing in the
// filter opens the groups that hold a match. Picking one emits "pick" {name}; what happens then (unsaved-edit warning,
// loading) is main.js's business.

import { h } from "./dom.js";

const COLLAPSED_KEY = "toonlab.presetGroups.collapsed";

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
    this.collapsed = new Set(readList(COLLAPSED_KEY));
    filter.addEventListener("input", () => {
      const needle = this.filter.value.trim();
      if (needle) for (const p of this._matching()) this.collapsed.delete(groupOf(p));
      this._saveCollapsed();
      this._render();
    });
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

  /** The preset next to `name` in the list as shown (the one after it, else the one before):
   * where the selection goes when `name` is deleted. */
  neighbour(name) {
    const order = this._grouped(this.presets).flatMap(([, list]) => list.map((p) => p.name));
    const i = order.indexOf(name);
    if (i < 0) return order[0] ?? null;
    return order[i + 1] ?? order[i - 1] ?? null;
  }

  select(name) {
    this.current = name;
    const group = this.presets.find((p) => p.name === name);
    if (group && this.collapsed.delete(groupOf(group))) this._render();
    for (const li of this.list.querySelectorAll('[role="option"]')) {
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

  _matching() {
    const needle = this.filter.value.trim().toLowerCase();
    // Every preset the server lists is shown, whatever its method (material, edges, post).
    return this.presets.filter((p) =>
      !needle || `${p.name} ${p.technique} ${passes(p)} ${p.mesh} ${p.description}`.toLowerCase().includes(needle),
    );
  }

  /** [[group, presets], …]: material techniques in listing order, then edges, then post. */
  _grouped(presets) {
    const groups = new Map();
    for (const p of presets) {
      const key = groupOf(p);
      if (!groups.has(key)) groups.set(key, []);
      groups.get(key).push(p);
    }
    const rank = (key) => (key === "post" ? 2 : key === "edges" ? 1 : 0);
    return [...groups].sort((a, b) => rank(a[0]) - rank(b[0]));
  }

  _saveCollapsed() {
    try {
      localStorage.setItem(COLLAPSED_KEY, JSON.stringify([...this.collapsed]));
    } catch {
      // storage full or off: the groups just open again next time
    }
  }

  _toggle(group) {
    if (!this.collapsed.delete(group)) this.collapsed.add(group);
    this._saveCollapsed();
    this._render();
    this.list.querySelector(`.pgroup[data-group="${group}"] > .pgroup-head`)?.focus();
  }

  _render() {
    const total = new Map(this._grouped(this.presets).map(([g, list]) => [g, list.length]));
    this.list.replaceChildren(
      ...this._grouped(this._matching()).map(([group, list]) => {
        const open = !this.collapsed.has(group);
        const id = `preset-group-${group}`;
        const count = list.length === total.get(group) ? `${list.length}` : `${list.length} of ${total.get(group)}`;
        return h(
          "div",
          { class: "pgroup", role: "group", "aria-label": `${group}: ${count} presets`, dataset: { group } },
          h(
            "button",
            {
              class: "pgroup-head",
              "aria-expanded": String(open),
              "aria-controls": id,
              title: open ? `Fold the ${group} presets away` : `Show the ${group} presets`,
              onclick: () => this._toggle(group),
            },
            h("span", { class: "pgroup-name" }, group),
            h("span", { class: "pgroup-count" }, count),
          ),
          h("ul", { id, role: "listbox", "aria-label": `${group} presets`, hidden: !open }, list.map((p) => this._item(p))),
        );
      }),
    );
  }

  _item(p) {
    const src = `${p.image}?v=${this.version}`;
    return h(
      "li",
      {
        role: "option",
        dataset: { name: p.name },
        title: p.description ? `${p.name}: ${p.description}` : p.name, // the full name too: it may be cut off
        "aria-selected": String(p.name === this.current),
        tabIndex: p.name === this.current ? 0 : -1,
        onclick: () => this._pick(p.name),
      },
      h("img", { alt: "", loading: "lazy", dataset: { src }, src: this.thumbs ? src : undefined }),
      h("span", { class: "pname" }, p.name),
      h("span", { class: "pmeta" }, [p.technique, passes(p), p.mesh.replace(/^builtin:/, "")].filter(Boolean).join(" · ")),
    );
  }

  _pick(name) {
    this.dispatchEvent(new CustomEvent("pick", { detail: { name } }));
  }

  _keys(e) {
    const items = [...this.list.querySelectorAll('ul:not([hidden]) > [role="option"]')];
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

/** Which group a preset is listed in: what it shows off (a post effect, an edge technique) before
 * its material. */
function groupOf(p) {
  if (p.post?.length) return "post";
  if (p.edges?.length) return "edges";
  return p.technique || "other";
}

function readList(key) {
  try {
    const v = JSON.parse(localStorage.getItem(key) || "[]");
    return Array.isArray(v) ? v.map(String) : [];
  } catch {
    return [];
  }
}

/** The preset's edge and post techniques, when the listing names them (`edges`, `post`: names
 * or entries), as "sobel + explicit_edges". */
function passes(p) {
  const names = [...(p.edges || []), ...(p.post || [])].map((e) => (typeof e === "string" ? e : e?.technique));
  return names.filter(Boolean).join(" + ");
}
