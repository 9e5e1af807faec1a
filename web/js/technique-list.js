// A preset's list of pass entries ({"technique": NAME, "params": {...}}: `edges`, later `post`)
// as an editable list: pick a technique of the list's kind and add it (its defaults from
// GET /api/techniques fill the params), move entries up and down, remove them, and edit each
// entry's params with the controls SchemaForm makes from that technique's schema, exactly as the
// material's. No technique has UI code of its own here.
//
// Every change to the list's shape is one structural doc.set of the whole list, so the panel
// rebuilds, the pass inspector relists its targets and the stream renders the new list; params
// edits are ordinary (non-structural) sets and stream live like the material's.

import { h } from "./dom.js";
import { labelOf } from "./field-labels.js";
import { tagOf } from "./schema-form.js";

export class TechniqueList {
  /**
   * @param form SchemaForm of the panel (its doc, $defs and registered controls)
   * @param techniques Map name -> {name, kind, title, description, defaults} (GET /api/techniques)
   * @param kind "edge" or "post": which techniques this list takes
   * @param noun, plural what one entry and several are called in labels ("edge pass")
   * @param announce (text) => void: tell screen readers what a move or remove did
   */
  constructor({ form, techniques, kind, noun, plural, announce }) {
    this.form = form;
    this.doc = form.doc;
    this.techniques = techniques;
    this.kind = kind;
    this.noun = noun;
    this.plural = plural;
    this.announce = announce || (() => {});
    this.collapsed = new WeakSet(); // entry objects folded by the person (survive reorders)
    this.focusNext = null; // {index, action}: refocus a button after the rebuild a click caused
    this.lastPicked = ""; // the add picker keeps the technique added last
  }

  /** The techniques of this kind, in the server's order. */
  available() {
    return [...this.techniques.values()].filter((t) => t.kind === this.kind);
  }

  title(name) {
    return this.techniques.get(name)?.title || labelOf(name);
  }

  /** The whole control: add row, then one block per entry. `schema` is the list's schema. */
  render(schema, path) {
    const s = this.form.deref(schema);
    const list = this.entries(path);
    const max = s.maxItems ?? Infinity;
    const box = h(
      "div",
      { class: "tech-list", role: "group", "aria-label": `${labelOf(path.at(-1))} list`, dataset: { path: path.join(".") } },
      this.addRow(path, list.length, max),
      list.length
        ? h("ol", { class: "tech-entries" }, list.map((entry, i) => this.entry(s, path, entry, i, list.length)))
        : h("p", { class: "note tech-empty" }, `No ${this.plural}: the image is the material alone.`),
    );
    // Errors that name the list itself (too many entries) show under it.
    this.form.register(path, () => {}, box);
    return box;
  }

  entries(path) {
    const v = this.doc.get(path);
    return Array.isArray(v) ? v : [];
  }

  addRow(path, count, max) {
    const techs = this.available();
    const none = techs.length === 0;
    const full = count >= max;
    const select = h(
      "select",
      { "aria-label": `${this.noun} technique to add`, disabled: none, class: "tech-pick" },
      none
        ? h("option", { value: "" }, `no ${this.kind} techniques exist yet`)
        : pickerOptions(techs),
    );
    if (!none) select.value = this.lastPicked && techs.some((t) => t.name === this.lastPicked) ? this.lastPicked : techs[0].name;
    const add = h(
      "button",
      {
        class: "mini tech-add",
        disabled: none || full,
        title: none ? `No ${this.kind} techniques exist yet` : full ? `At most ${max}` : `Add this ${this.noun} at the end`,
        "aria-label": `add ${this.noun}`,
      },
      "+ add",
    );
    add.addEventListener("click", () => {
      const name = select.value;
      const tech = this.techniques.get(name);
      if (!tech) return;
      this.lastPicked = name;
      const list = [...this.entries(path)];
      // The server's defaults for every parameter, so the saved preset says what it renders.
      list.push({ technique: name, params: structuredClone(tech.defaults ?? {}) });
      this.focusNext = { index: list.length - 1, action: "toggle" };
      this.set(path, list);
      this.announce(`Added ${this.title(name)} as ${this.noun} ${list.length}`);
    });
    return h("div", { class: "tech-add-row ctl" }, select, add);
  }

  entry(listSchema, path, entry, i, count) {
    const name = entry?.technique;
    const tech = this.techniques.get(name);
    const label = `${this.noun} ${i + 1}, ${this.title(name)}`;
    const entryPath = [...path, i];
    const open = !this.collapsed.has(entry);
    const button = (action, text, title, disabled) => {
      const b = h("button", { class: "mini icon", title, "aria-label": `${title}: ${label}`, disabled, dataset: { action } }, text);
      b.addEventListener("click", () => this.act(path, i, action, entry));
      if (this.focusNext?.index === i && this.focusNext.action === action) {
        this.focusNext = null;
        queueMicrotask(() => b.isConnected && b.focus());
      }
      return b;
    };
    // Moving to an end disables that button: keep the focus on the entry's other move button.
    if (this.focusNext?.index === i && ((this.focusNext.action === "up" && i === 0) || (this.focusNext.action === "down" && i === count - 1))) {
      this.focusNext.action = this.focusNext.action === "up" ? "down" : "up";
    }
    const toggle = button("toggle", open ? "▾" : "▸", "Show parameters", false);
    toggle.setAttribute("aria-expanded", String(open));
    // The buttons float right so that a long title wraps under them, using the full width.
    const head = h(
      "div",
      { class: "tech-head" },
      h(
        "span",
        { class: "tech-buttons" },
        button("up", "↑", "Move up", i === 0),
        button("down", "↓", "Move down", i === count - 1),
        button("remove", "×", "Remove", false),
      ),
      toggle,
      h("span", { class: "tech-index dim" }, `${i + 1}`),
      h("span", { class: "tech-name", title: summary(tech?.description) || name || "" }, this.title(name)),
    );
    const body = this.params(listSchema, entryPath, entry);
    body.hidden = !open;
    toggle.setAttribute("aria-controls", (body.id = `tech-${path.join("-")}-${i}`));
    toggle.addEventListener("click", () => {
      const show = body.hidden;
      body.hidden = !show;
      toggle.textContent = show ? "▾" : "▸";
      toggle.setAttribute("aria-expanded", String(show));
      if (show) this.collapsed.delete(entry);
      else this.collapsed.add(entry);
    });
    const li = h(
      "li",
      // A plain list item, named (role "group" inside the <ol> would break the list for readers).
      { class: "tech-entry", "aria-label": label, dataset: { path: entryPath.join("."), technique: name ?? "" } },
      head,
      body,
    );
    this.form.register(entryPath, () => {}, li);
    return li;
  }

  /** The entry's params, from its technique's variant of the list's item schema. */
  params(listSchema, entryPath, entry) {
    const variant = this.variantFor(listSchema.items, entry?.technique);
    const paramsPath = [...entryPath, "params"];
    if (!variant?.properties?.params) {
      // A technique this server does not know: keep its params editable as JSON.
      return h("div", { class: "tech-params" }, this.form.field({}, paramsPath, "params"));
    }
    return h("div", { class: "tech-params" }, this.form.fields(variant.properties.params, paramsPath));
  }

  /** The variant of a (discriminated) union of entries whose `technique` const is `name`. */
  variantFor(itemSchema, name) {
    const item = this.form.deref(itemSchema || {});
    const union = this.form.unionInfo(item);
    const variants = union ? union.variants : [item];
    return variants.find((v) => tagOf(this.form.deref(v.properties?.technique || {})) === name) || null;
  }

  act(path, i, action, entry) {
    const list = [...this.entries(path)];
    const title = this.title(entry?.technique);
    if (action === "toggle") return; // handled in place by the button (no value changes)
    if (action === "remove") {
      list.splice(i, 1);
      // Focus the entry that takes this place, else the add button.
      this.focusNext = list.length ? { index: Math.min(i, list.length - 1), action: "remove" } : null;
      this.set(path, list);
      if (!list.length) queueMicrotask(() => document.querySelector(`.tech-list[data-path="${path.join(".")}"] .tech-add`)?.focus());
      this.announce(`Removed ${title}; ${list.length} ${list.length === 1 ? this.noun : this.plural} left`);
      return;
    }
    const j = action === "up" ? i - 1 : i + 1;
    if (j < 0 || j >= list.length) return;
    [list[i], list[j]] = [list[j], list[i]];
    this.focusNext = { index: j, action };
    this.set(path, list);
    this.announce(`Moved ${title} to position ${j + 1} of ${list.length}`);
  }

  set(path, list) {
    this.doc.set(path, list, { structural: true, origin: "controls" });
  }
}

/** A technique's description (its module docstring) up to the first blank line: a tooltip. */
function summary(text) {
  return (text || "").split(/\n\s*\n/)[0].replace(/\s+/g, " ").trim();
}

/** The add menu: titles "Group: name (details)" become option "name" under optgroup "Group", so
 * the closed menu stays short; the tooltip keeps the whole title and the description's gist. */
function pickerOptions(techs) {
  const groups = new Map();
  for (const t of techs) {
    const title = t.title || labelOf(t.name);
    const colon = title.indexOf(": ");
    const group = colon > 0 ? title.slice(0, colon) : "";
    const text = (colon > 0 ? title.slice(colon + 2) : title).replace(/\s*\([^)]*\)\s*$/, "");
    const tip = [title, summary(t.description)].filter(Boolean).join(": ");
    if (!groups.has(group)) groups.set(group, []);
    groups.get(group).push(h("option", { value: t.name, title: tip }, text));
  }
  return [...groups].map(([label, options]) => (label ? h("optgroup", { label }, options) : options));
}
