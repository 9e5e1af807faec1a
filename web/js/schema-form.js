// Controls generated from JSON Schema (pydantic v2 output), so that a new technique parameter
// needs no UI code. Handles: $ref/$defs, allOf-wrapped refs, number/integer with bounds (slider +
// number field; exclusive bounds too), multipleOf or x-step as the step, enums and consts
// (Literal), booleans (toggle), colours (format "color": '#rrggbb' strings, or [r, g, b] float
// arrays for user uniforms), tuples (prefixItems: vector fields), lists (items: add/remove),
// nested objects, anyOf [X, null] (optional: "default" until set), and discriminated unions
// (oneOf + discriminator, or a const property every variant has: a select that switches the
// variant). Anything else falls back to a JSON text field rather than being hidden.
//
// The form reads and writes a PresetDocument by path; it never owns the values.

import { fmt, h } from "./dom.js";
import { labelOf } from "./field-labels.js";
import { applyFieldRules } from "./field-rules.js";

const INDEX = "*";

export class SchemaForm {
  /**
   * @param doc PresetDocument
   * @param root schema holding the $defs that $refs point into
   * @param options {hooks: {"a.b.*.c": (ctx) => Element|null}, unionLabel(path, tag, variant),
   *   variantDefaults(path, tag, variant), label(name, schema)}
   */
  constructor(doc, root, options = {}) {
    this.doc = doc;
    this.root = root;
    this.hooks = options.hooks || {};
    this.unionLabel = options.unionLabel || (() => null);
    this.variantDefaults = options.variantDefaults || (() => null);
    // (schema, path) => {el, update} | null: a special control for a kind of value (image refs)
    this.widget = options.widget || (() => null);
    this.controls = [];
    // Fields whose schema declares x-active-when / x-bounds (field-rules.js), re-checked after
    // every change once the controls have caught up.
    this.rules = [];
    let queued = false;
    doc.addEventListener("change", () => {
      if (queued) return;
      queued = true;
      requestAnimationFrame(() => {
        queued = false;
        this.applyRules();
      });
    });
  }

  applyRules() {
    applyFieldRules(this);
  }

  /** Forget registered controls (before the owner rebuilds its sections). */
  reset() {
    this.controls = [];
    this.rules = [];
  }

  // -- schema helpers -------------------------------------------------------------------------

  deref(schema) {
    let out = schema || {};
    for (let guard = 0; guard < 32; guard++) {
      if (out.$ref) {
        const { $ref, ...rest } = out;
        out = { ...this.lookup($ref), ...rest };
      } else if (out.allOf && out.allOf.length === 1) {
        const { allOf, ...rest } = out;
        out = { ...allOf[0], ...rest };
      } else {
        return out;
      }
    }
    return out;
  }

  lookup(ref) {
    if (!ref.startsWith("#/")) return {};
    let node = this.root;
    for (const part of ref.slice(2).split("/")) node = node?.[part];
    return node || {};
  }

  /** A plausible value for a schema with no default: used when a person adds an item. */
  defaultsFor(schema, t = 0) {
    const s = this.deref(schema);
    if (s.default !== undefined) return structuredClone(s.default);
    if (s.const !== undefined) return s.const;
    if (s.enum) return s.enum[0];
    const union = this.unionInfo(s);
    if (union) return union.nullable ? null : this.defaultsFor(union.variants[0], t);
    const type = Array.isArray(s.type) ? s.type[0] : s.type;
    if (type === "object" || s.properties) {
      const out = {};
      const required = new Set(s.required || []);
      for (const [key, prop] of Object.entries(s.properties || {})) {
        const p = this.deref(prop);
        if (p.default !== undefined) out[key] = structuredClone(p.default);
        else if (required.has(key)) out[key] = this.defaultsFor(p, t);
      }
      return out;
    }
    if (type === "array") {
      if (s.prefixItems) return s.prefixItems.map((item) => this.defaultsFor(item, t));
      const n = s.minItems || 0;
      return Array.from({ length: n }, (_, i) => this.defaultsFor(s.items, n > 1 ? i / (n - 1) : 0));
    }
    if (type === "number" || type === "integer") {
      const { lo, hi } = bounds(s, type === "integer");
      if (Number.isFinite(lo) && Number.isFinite(hi)) {
        const v = lo + (hi - lo) * t;
        return type === "integer" ? Math.round(v) : v;
      }
      return Number.isFinite(lo) ? lo : 0;
    }
    if (type === "boolean") return false;
    if (type === "string" && s.format === "color") {
      const c = Math.round(255 * t).toString(16).padStart(2, "0");
      return `#${c}${c}${c}`;
    }
    return type === "string" ? "" : null;
  }

  unionInfo(s) {
    const list = s.oneOf || s.anyOf;
    if (!list) return null;
    const variants = list.map((v) => this.deref(v));
    const nonNull = variants.filter((v) => v.type !== "null");
    const nullable = nonNull.length < variants.length;
    let prop = s.discriminator?.propertyName;
    if (!prop && nonNull.length > 1) {
      const first = nonNull[0].properties || {};
      prop = Object.keys(first).find((key) =>
        nonNull.every((v) => tagOf(this.deref(v.properties?.[key] || {})) !== undefined),
      );
    }
    return { variants: nonNull, nullable, prop };
  }

  valueAt(path, schema) {
    const v = this.doc.get(path);
    return v === undefined ? this.deref(schema).default : v;
  }

  // -- fields ---------------------------------------------------------------------------------

  /** A labelled control for one property (or a group for an object/list). */
  field(schema, path, label) {
    const hook = this.hooks[hookKey(path)];
    if (hook) {
      const out = hook({ schema: this.deref(schema), path, label, form: this });
      if (out !== undefined) return out;
    }
    const s = this.deref(schema);
    const union = this.unionInfo(s);
    if (union && union.prop) return this.unionField(s, union, path, label);
    if (union && union.nullable && union.variants.length === 1) {
      return this.optionalField({ ...union.variants[0], description: s.description, default: s.default }, path, label);
    }
    if (union && union.variants.every((v) => tagOf(v) !== undefined)) {
      return this.row(s, path, label, this.select(s, path, union.variants.map(tagOf)));
    }
    const type = Array.isArray(s.type) ? s.type.find((t) => t !== "null") : s.type;
    if (s.enum) return this.row(s, path, label, this.select(s, path, s.enum));
    if (s.const !== undefined) return null; // fixed by the schema: nothing to choose
    if (type === "boolean") return this.row(s, path, label, this.toggle(s, path));
    if (type === "number" || type === "integer") {
      return this.row(s, path, label, this.number(s, path, type === "integer"));
    }
    if (type === "string") {
      const special = this.widget(s, path);
      if (special) return this.row(s, path, label, special);
      if (s.format === "color") return this.row(s, path, label, this.color(s, path));
      return this.row(s, path, label, this.text(s, path));
    }
    if (type === "array") return this.arrayField(s, path, label);
    if ((type === "object" || s.properties) && s.properties) return this.objectField(s, path, label);
    return this.row(s, path, label, this.json(s, path), true);
  }

  /** The child fields of an object schema, in schema order. */
  fields(schema, path, { skip = [] } = {}) {
    const s = this.deref(schema);
    const out = [];
    for (const [key, prop] of Object.entries(s.properties || {})) {
      if (skip.includes(key)) continue;
      const el = this.field(prop, [...path, key], labelOf(key));
      if (el) out.push(el);
      const p = this.deref(prop);
      if (el && (p["x-active-when"] || p["x-bounds"])) this.rules.push({ el, path: [...path, key], parent: s, schema: p });
    }
    return out;
  }

  row(s, path, label, control, wide = false) {
    const tip = s.description || "";
    const el = h(
      "div",
      { class: `field${wide ? " wide" : ""}`, dataset: { path: path.join(".") } },
      label !== null ? h("label", { title: tip || label }, label) : null,
      control.el,
    );
    this.register(path, control.update, el);
    return el;
  }

  register(path, update, el) {
    const control = { path, update, el };
    this.controls.push(control);
    update(this.valueAt(path, {}) ?? undefined);
    return control;
  }

  /** Re-read every control's value (after the camera, a reload or an undo changed the doc). */
  refresh() {
    for (const c of this.controls) {
      if (c.el.contains(document.activeElement) && document.activeElement.type !== "range") continue;
      c.update(this.doc.get(c.path));
    }
  }

  set(path, value, structural = false) {
    this.doc.set(path, value, { structural, origin: "controls" });
  }

  // -- primitive controls: each returns {el, update(value)} -------------------------------------

  number(s, path, integer) {
    const { lo, hi } = bounds(s, integer);
    const step = s.multipleOf || s["x-step"] || (integer ? 1 : niceStep(hi - lo));
    const box = h("input", { type: "number", step: String(step), "aria-label": path.at(-1) });
    if (Number.isFinite(lo)) box.min = String(lo);
    if (Number.isFinite(hi)) box.max = String(hi);
    let slider = null;
    if (Number.isFinite(lo) && Number.isFinite(hi)) {
      slider = h("input", {
        type: "range",
        min: String(lo),
        max: String(hi),
        step: String(step),
        "aria-label": path.at(-1),
      });
      slider.addEventListener("input", () => {
        const v = Number(slider.value);
        box.value = fmt(v);
        box.classList.remove("invalid");
        this.set(path, v);
      });
    }
    box.addEventListener("input", () => {
      const v = Number(box.value);
      // min/max as they are now: field-rules.js narrows them by a sibling's value.
      const ok =
        box.value !== "" && Number.isFinite(v) && (!integer || Number.isInteger(v)) &&
        !(v < Number(box.min || -Infinity)) && !(v > Number(box.max || Infinity));
      box.classList.toggle("invalid", !ok);
      if (!ok) return;
      if (slider) slider.value = String(v);
      this.set(path, v);
    });
    box.addEventListener("change", () => box.classList.contains("invalid") || (box.value = fmt(Number(box.value))));
    const update = (v) => {
      const value = v ?? s.default;
      box.value = value === undefined || value === null ? "" : fmt(value);
      box.classList.remove("invalid");
      if (slider && typeof value === "number") slider.value = String(value);
    };
    return { el: h("div", { class: "ctl" }, slider, box), update };
  }

  select(s, path, values) {
    const sel = h(
      "select",
      { "aria-label": path.at(-1) },
      values.map((v) => h("option", { value: JSON.stringify(v) }, labelOf(String(v)))),
    );
    // Option values are the JSON of the enum values, so 4 stays a number and "4" a string.
    sel.addEventListener("change", () => this.set(path, JSON.parse(sel.value)));
    const update = (v) => {
      const value = v ?? s.default;
      sel.value = JSON.stringify(values.includes(value) ? value : values[0]);
    };
    return { el: h("div", { class: "ctl" }, sel), update };
  }

  toggle(s, path) {
    const box = h("input", { type: "checkbox", role: "switch", "aria-label": path.at(-1) });
    box.addEventListener("change", () => this.set(path, box.checked));
    const update = (v) => {
      box.checked = Boolean(v ?? s.default);
    };
    return { el: h("div", { class: "ctl" }, h("span", { class: "switch" }, box)), update };
  }

  /** '#rrggbb' (format color) or, for an array schema, [r, g, b(, a)] floats in 0..1. */
  color(s, path) {
    const asArray = s.type === "array";
    const picker = h("input", { type: "color", "aria-label": path.at(-1) });
    const hex = h("input", { type: "text", class: "hex", spellcheck: false, "aria-label": `${path.at(-1)} hex` });
    const write = (text) => {
      if (!asArray) return this.set(path, text.toLowerCase());
      const rgb = [1, 3, 5].map((i) => Number((parseInt(text.slice(i, i + 2), 16) / 255).toFixed(4)));
      const old = this.doc.get(path);
      this.set(path, Array.isArray(old) && old.length === 4 ? [...rgb, old[3]] : rgb);
    };
    picker.addEventListener("input", () => {
      hex.value = picker.value;
      write(picker.value);
    });
    hex.addEventListener("input", () => {
      const ok = /^#[0-9a-fA-F]{6}$/.test(hex.value);
      hex.classList.toggle("invalid", !ok);
      if (ok) {
        picker.value = hex.value.toLowerCase();
        write(hex.value);
      }
    });
    const update = (v) => {
      const value = v ?? s.default;
      const text = Array.isArray(value) ? toHex(value) : typeof value === "string" ? value : "#000000";
      picker.value = text;
      hex.value = text;
      hex.classList.remove("invalid");
    };
    return { el: h("div", { class: "ctl" }, picker, hex), update };
  }

  text(s, path) {
    const long = (s.maxLength || 0) >= 500;
    const input = long
      ? h("textarea", { rows: 3, spellcheck: true, "aria-label": path.at(-1) })
      : h("input", { type: "text", spellcheck: false, "aria-label": path.at(-1) });
    if (s.pattern && !long) input.pattern = s.pattern;
    if (s.maxLength) input.maxLength = s.maxLength;
    // On change, not per key: text rarely changes the image and each send is a render.
    input.addEventListener("change", () => {
      if (s.pattern && !new RegExp(s.pattern).test(input.value)) {
        input.classList.add("invalid");
        return;
      }
      input.classList.remove("invalid");
      this.set(path, input.value);
    });
    const update = (v) => {
      input.value = v ?? s.default ?? "";
    };
    return { el: h("div", { class: "ctl" }, input), update };
  }

  json(s, path) {
    const area = h("textarea", { rows: 3, spellcheck: false, class: "json", "aria-label": path.at(-1) });
    area.addEventListener("change", () => {
      try {
        this.set(path, area.value.trim() === "" ? undefined : JSON.parse(area.value), true);
        area.classList.remove("invalid");
      } catch {
        area.classList.add("invalid");
      }
    });
    const update = (v) => {
      area.value = v === undefined ? "" : JSON.stringify(v);
    };
    return { el: h("div", { class: "ctl" }, area), update };
  }

  vector(s, path) {
    const items = s.prefixItems.map((item) => this.deref(item));
    const inputs = items.map((item, i) => {
      const integer = item.type === "integer";
      const { lo, hi } = bounds(item, integer);
      const box = h("input", { type: "number", step: integer ? "1" : "0.05", "aria-label": `${path.at(-1)}[${i}]` });
      if (Number.isFinite(lo)) box.min = String(lo);
      if (Number.isFinite(hi)) box.max = String(hi);
      box.addEventListener("input", () => {
        const v = Number(box.value);
        const ok = box.value !== "" && Number.isFinite(v) && !(v < lo) && !(v > hi);
        box.classList.toggle("invalid", !ok);
        if (!ok) return;
        const current = [...(this.valueAt(path, s) || this.defaultsFor(s))];
        current[i] = v;
        this.set(path, current);
      });
      return box;
    });
    const update = (v) => {
      const value = v ?? s.default ?? [];
      inputs.forEach((box, i) => {
        box.value = value[i] === undefined ? "" : fmt(value[i]);
        box.classList.remove("invalid");
      });
    };
    return { el: h("div", { class: "ctl" }, h("div", { class: "vec" }, inputs)), update };
  }

  // -- composite fields -----------------------------------------------------------------------

  optionalField(inner, path, label) {
    const special = this.widget(inner, path);
    if (special) return this.row(inner, path, label, special); // it has its own "none"
    const v = this.doc.get(path);
    if (v === null || v === undefined) {
      const set = h("button", { class: "mini", title: "Give this a value" }, "set");
      set.addEventListener("click", () => this.set(path, this.defaultsFor({ ...inner, default: undefined }), true));
      const el = h(
        "div",
        { class: "field", dataset: { path: path.join(".") } },
        h("label", { title: inner.description || label }, label),
        h("div", { class: "ctl" }, h("span", { class: "unset" }, "none"), set),
      );
      this.register(path, () => {}, el);
      return el;
    }
    const field = this.field(inner, path, label);
    const clear = h("button", { class: "mini", title: "Back to none (the default)" }, "×");
    clear.addEventListener("click", () => this.set(path, null, true));
    field?.querySelector(".ctl")?.append(clear);
    return field;
  }

  unionField(s, union, path, label) {
    const { prop, variants } = union;
    const value = this.doc.get(path) ?? s.default ?? this.defaultsFor(variants[0]);
    const tags = variants.map((v) => tagOf(this.deref(v.properties?.[prop] || {})));
    let index = Math.max(0, tags.indexOf(value?.[prop]));
    const sel = h(
      "select",
      { "aria-label": `${path.at(-1) ?? "variant"} ${prop}` },
      variants.map((v, i) =>
        h("option", { value: String(tags[i]) }, this.unionLabel(path, tags[i], v) || labelOf(String(tags[i]))),
      ),
    );
    sel.value = String(tags[index]);
    sel.addEventListener("change", () => {
      const next = tags.map(String).indexOf(sel.value);
      const old = this.doc.get(path) || {};
      this.set(path, this.switchVariant(old, variants[index], variants[next], prop, tags[next], path), true);
      index = next;
    });
    const variant = variants[index];
    const box = h(
      "div",
      { class: "subgroup", dataset: { path: path.join(".") } },
      h("div", { class: "field" }, h("label", { title: s.description || prop }, label ? `${label} ${prop}` : prop), h("div", { class: "ctl" }, sel)),
      this.fields(variant, path, { skip: [prop] }),
    );
    this.register(path, () => {}, box);
    return box;
  }

  /** Keep what both variants share (same type, same $ref), take the new one's defaults. */
  switchVariant(old, from, to, prop, tag, path) {
    const preset = this.variantDefaults(path, tag, to);
    if (preset) return preset;
    const out = { [prop]: tag };
    const required = new Set(to.properties ? to.required || [] : []);
    for (const [key, schema] of Object.entries(to.properties || {})) {
      if (key === prop) continue;
      const before = from?.properties?.[key];
      if (old[key] !== undefined && before && sameShape(before, schema)) out[key] = old[key];
      else if (this.deref(schema).default !== undefined) out[key] = structuredClone(this.deref(schema).default);
      else if (required.has(key)) out[key] = this.defaultsFor(schema);
    }
    return out;
  }

  objectField(s, path, label) {
    return h(
      "div",
      { class: "subgroup", dataset: { path: path.join(".") } },
      label ? h("div", { class: "sub-title", title: s.description || "" }, label) : null,
      this.fields(s, path),
    );
  }

  arrayField(s, path, label) {
    if (s.format === "color") return this.row(s, path, label, this.color(s, path));
    if (s.prefixItems && s.prefixItems.every((i) => ["number", "integer"].includes(this.deref(i).type))) {
      return this.row(s, path, label, this.vector(s, path));
    }
    const item = this.deref(s.items || {});
    const value = this.doc.get(path) ?? s.default;
    const max = s.maxItems ?? Infinity;
    const min = s.minItems ?? 0;
    if (!Array.isArray(value)) {
      // No value and no default: the server's default applies until the person edits it.
      const edit = h("button", { class: "mini", title: "Start from an editable list" }, "edit");
      edit.addEventListener("click", () => this.set(path, this.defaultsFor({ ...s, default: undefined }), true));
      const el = h(
        "div",
        { class: "field", dataset: { path: path.join(".") } },
        h("label", { title: s.description || label }, label),
        h("div", { class: "ctl" }, h("span", { class: "unset" }, "server default"), edit),
      );
      this.register(path, () => {}, el);
      return el;
    }
    const add = h("button", { class: "mini", title: `Add (at most ${max})`, disabled: value.length >= max }, "+ add");
    add.addEventListener("click", () => {
      const list = [...(this.doc.get(path) || [])];
      list.push(this.defaultsFor(item, list.length ? 1 : 0));
      this.set(path, list, true);
    });
    const rows = value.map((_v, i) => {
      const remove = h("button", { class: "mini", title: "Remove", disabled: value.length <= min }, "×");
      remove.addEventListener("click", () => {
        const list = [...(this.doc.get(path) || [])];
        list.splice(i, 1);
        this.set(path, list, true);
      });
      if (isSmallRecord(item, this)) {
        // A small record (a gradient stop: position + colour) fits on one line.
        const parts = Object.entries(item.properties).map(([key, prop]) => {
          const row = this.field(prop, [...path, i, key], null);
          const ctl = row?.querySelector(".ctl");
          if (ctl) ctl.title = labelOf(key);
          return ctl;
        });
        return h("div", { class: "field compact", dataset: { path: [...path, i].join(".") } },
          h("span", { class: "label dim" }, `${i + 1}`), h("div", { class: "ctl" }, parts, remove));
      }
      const inner = this.field(item, [...path, i], null);
      if (inner?.classList.contains("subgroup")) {
        inner.prepend(h("div", { class: "sub-title" }, `${i + 1}`, h("span", { class: "spacer" }), remove));
        return inner;
      }
      return h("div", { class: "field" }, h("span", { class: "label dim" }, `${i + 1}`), h("div", { class: "ctl" }, inner?.querySelector(".ctl") || inner, remove));
    });
    return h(
      "div",
      { class: "subgroup", dataset: { path: path.join(".") } },
      h("div", { class: "sub-title", title: s.description || "" }, label, h("span", { class: "spacer" }), add),
      rows,
    );
  }

  // -- errors ---------------------------------------------------------------------------------

  /** Mark the controls that validation errors point at: [{loc, msg}] (pydantic's shape). */
  showErrors(errors = []) {
    for (const el of this.controls.map((c) => c.el)) {
      el.classList.remove("error");
      el.querySelector(":scope > .err-msg")?.remove();
    }
    const unmatched = [];
    for (const error of errors) {
      const loc = (error.loc || []).filter((p) => p !== "body");
      const best = this.bestControl(loc);
      if (!best) {
        unmatched.push(error);
        continue;
      }
      best.el.classList.add("error");
      best.el.append(h("div", { class: "err-msg" }, error.msg));
    }
    return unmatched;
  }

  /** The control whose path is the longest subsequence of loc ending at loc's last key
   * (pydantic puts a discriminated union's tag inside loc: material.cel.params.threshold). */
  bestControl(loc) {
    const want = loc.map(String);
    let best = null;
    let bestScore = -1;
    for (const c of this.controls) {
      const path = c.path.map(String);
      if (!path.length || !isSubsequence(path, want)) continue;
      const score = path.length + (path.at(-1) === want.at(-1) ? 1000 : 0);
      if (score > bestScore) {
        best = c;
        bestScore = score;
      }
    }
    return best;
  }
}

// -- helpers ----------------------------------------------------------------------------------

/** The value a const-like schema fixes (a union variant's tag), else undefined. */
export function tagOf(s) {
  if (s.const !== undefined) return s.const;
  if (s.enum && s.enum.length === 1) return s.enum[0];
  return undefined;
}

function bounds(s, integer) {
  const eps = integer ? 1 : 0;
  let lo = s.minimum ?? (s.exclusiveMinimum !== undefined ? s.exclusiveMinimum + eps : undefined);
  let hi = s.maximum ?? (s.exclusiveMaximum !== undefined ? s.exclusiveMaximum - eps : undefined);
  if (!integer && s.exclusiveMinimum !== undefined && s.minimum === undefined) {
    // A float that must be above lo: start the slider one step above it.
    const span = (hi ?? lo + 1) - lo;
    lo = s.exclusiveMinimum + niceStep(span);
  }
  if (!integer && s.exclusiveMaximum !== undefined && s.maximum === undefined) {
    hi = s.exclusiveMaximum - niceStep(s.exclusiveMaximum - (lo ?? 0));
  }
  return { lo: lo ?? -Infinity, hi: hi ?? Infinity };
}

/** A round step giving a slider about 200 positions: 1, 2 or 5 times a power of ten. */
export function niceStep(span) {
  if (!Number.isFinite(span) || span <= 0) return 0.01;
  const raw = span / 200;
  const pow = 10 ** Math.floor(Math.log10(raw));
  for (const m of [1, 2, 5, 10]) if (m * pow >= raw) return Number((m * pow).toPrecision(1));
  return raw;
}

/** An object of at most three scalar properties: drawn as one row inside a list. */
function isSmallRecord(item, form) {
  const props = Object.values(item.properties || {}).map((p) => form.deref(p));
  return (
    props.length > 0 && props.length <= 3 &&
    props.every((p) => ["number", "integer", "string", "boolean"].includes(p.type) && !p.anyOf)
  );
}

function sameShape(a, b) {
  if (a.$ref || b.$ref) return a.$ref === b.$ref;
  return a.type === b.type && a.type !== "object" && JSON.stringify(a.prefixItems) === JSON.stringify(b.prefixItems);
}

function isSubsequence(small, big) {
  let i = 0;
  for (const item of big) if (item === small[i]) i++;
  return i === small.length;
}

function hookKey(path) {
  return path.map((p) => (typeof p === "number" ? INDEX : p)).join(".");
}

function toHex(rgb) {
  return `#${rgb
    .slice(0, 3)
    .map((c) => Math.round(Math.min(1, Math.max(0, Number(c) || 0)) * 255).toString(16).padStart(2, "0"))
    .join("")}`;
}
