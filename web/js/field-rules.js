// Controls that explain themselves, from what the technique declares in its parameter schema
// (server/techniques/schema_rules.py), so no technique has page code of its own:
// - "x-active-when": [{sibling: [values…]}, …] — the field has an effect only while one of these
//   holds; otherwise its row is shown disabled, with the reason under it;
// - "x-bounds": [{kind, field, times, round, plus, message}] — a limit set by a sibling (cel's
//   highlight_texels under ramp_texels): the slider and the number field stop there and the
//   message stands under the field, in red while the value is past it.

import { fmt, h, setText } from "./dom.js";
import { labelOf } from "./field-labels.js";

/** Apply every rule the form recorded (SchemaForm.fields pushes {el, path, parent, schema}). */
export function applyFieldRules(form) {
  for (const rule of form.rules) {
    if (!rule.el.isConnected) continue;
    const sibling = (name) => form.valueAt([...rule.path.slice(0, -1), name], rule.parent.properties?.[name] || {});
    const when = rule.schema["x-active-when"];
    const active = !when || when.some((alt) => Object.entries(alt).every(([n, allowed]) => allowed.includes(sibling(n))));
    setInactive(rule.el, active ? "" : `Used only when ${describe(when)}`);
    applyBounds(rule, active ? rule.schema["x-bounds"] || [] : [], sibling, form.valueAt(rule.path, rule.schema));
  }
}

/** "mode is three tone or lake ramp, and method is texture; or debug is diffuse warp" */
export function describe(alternatives) {
  return alternatives
    .map((alt) =>
      Object.entries(alt)
        .map(([name, allowed]) => `${labelOf(name)} is ${allowed.map(valueText).join(" or ")}`)
        .join(", and "),
    )
    .join("; or ");
}

function valueText(v) {
  if (v === true) return "on";
  if (v === false) return "off";
  return labelOf(String(v));
}

function setInactive(el, reason) {
  const was = el.dataset.inactive || "";
  if (was === reason) return;
  el.classList.toggle("inactive", Boolean(reason));
  if (reason) el.dataset.inactive = reason;
  else delete el.dataset.inactive;
  for (const ctl of el.querySelectorAll("input, select, textarea, button")) {
    if (reason && !ctl.disabled) {
      ctl.disabled = true;
      ctl.dataset.ruleDisabled = "";
    } else if (!reason && "ruleDisabled" in ctl.dataset) {
      ctl.disabled = false;
      delete ctl.dataset.ruleDisabled;
    }
  }
  el.querySelector(":scope > .why")?.remove();
  if (reason) el.append(h("div", { class: "why" }, reason));
}

function applyBounds(rule, bounds, sibling, value) {
  const el = rule.el;
  // Found once per field (looked up again only if they left the page, an optional value unset).
  if (!rule.inputs?.length || !rule.inputs.every((i) => i.isConnected)) {
    rule.inputs = [...el.querySelectorAll(':scope > .ctl input[type="range"], :scope > .ctl input[type="number"]')];
  }
  const inputs = rule.inputs;
  if (!inputs.length) return;
  const integer = rule.schema.type === "integer";
  const step = Number(inputs[0].step) || (integer ? 1 : 0.01);
  for (const input of inputs) {
    // The schema's own bounds, kept from the first time (the attributes change below).
    if (!("staticMin" in input.dataset)) input.dataset.staticMin = input.min;
    if (!("staticMax" in input.dataset)) input.dataset.staticMax = input.max;
  }
  let lo = numberOr(inputs[0].dataset.staticMin, -Infinity);
  let hi = numberOr(inputs[0].dataset.staticMax, Infinity);
  const notes = [];
  let broken = false;
  for (const b of bounds) {
    const other = Number(sibling(b.field));
    if (!Number.isFinite(other)) continue;
    let limit = other * (b.times ?? 1);
    if (b.round === "ceil") limit = Math.ceil(limit);
    else if (b.round === "floor") limit = Math.floor(limit);
    limit += b.plus ?? 0;
    const upper = b.kind.endsWith("aximum");
    const exclusive = b.kind.startsWith("exclusive");
    const edge = exclusive ? (upper ? limit - step : limit + step) : limit;
    if (upper) hi = Math.min(hi, edge);
    else lo = Math.max(lo, edge);
    const bad = typeof value === "number" && (upper ? (exclusive ? value >= limit : value > limit) : exclusive ? value <= limit : value < limit);
    broken ||= bad;
    const words = upper ? (exclusive ? "under" : "at most") : exclusive ? "over" : "at least";
    notes.push(`${words} ${fmt(limit)}: ${b.message}`);
  }
  // Rules run after every change (a slider drag: every frame): the DOM is touched only where
  // something differs, or each run would relayout and repaint the panel.
  const min = Number.isFinite(lo) ? String(lo) : "";
  const max = Number.isFinite(hi) ? String(hi) : "";
  for (const input of inputs) {
    if (input.min !== min) input.min = min;
    if (input.max !== max) input.max = max;
  }
  const text = notes.join("; ");
  const msg = el.querySelector(":scope > .bound-msg");
  if (!text) {
    msg?.remove();
    if (el.classList.contains("bound-error")) el.classList.remove("bound-error"); // (a set each time)
    return;
  }
  if (el.classList.contains("bound-error") !== broken) el.classList.toggle("bound-error", broken);
  if (!msg) {
    el.append(h("div", { class: "bound-msg", role: broken ? "alert" : null }, text));
  } else if (msg.hasAttribute("role") !== broken) {
    msg.replaceWith(h("div", { class: "bound-msg", role: broken ? "alert" : null }, text)); // said anew
  } else {
    setText(msg, text);
  }
}

function numberOr(text, fallback) {
  return text === "" || text === undefined ? fallback : Number(text);
}
