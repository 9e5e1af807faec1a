// Per-pass GPU times in the pass inspector: the frame's metadata carries `passes`
// ([{name, ms}], GL timer queries around the scene pass, the G-buffer and every plan pass), shown
// beside the whole frame's render and PNG times; the target on view is marked. Called for every
// frame painted: the spans are made again only when the passes or the target change, otherwise
// only their numbers are set (a drag paints 25-40 frames a second).

import { h, setText } from "./dom.js";

const ms = (v) => (typeof v === "number" ? v.toFixed(2) : "–");

export function showPassTimes(el, meta) {
  const passes = Array.isArray(meta?.passes) ? meta.passes : [];
  const gpu = passes.reduce((sum, p) => sum + (typeof p.ms === "number" ? p.ms : 0), 0);
  const whole = `frame: render ${meta?.render_ms ?? "–"} ms, png ${meta?.encode_ms ?? "–"} ms`;
  const shape = JSON.stringify([meta?.target, passes.map((p) => p.name)]);
  if (el.dataset.shape !== shape) {
    el.dataset.shape = shape;
    el.passSpans = passes.map((p) => h("span", { class: p.name === meta.target ? "pass-time on" : "pass-time", dataset: { pass: p.name } }));
    el.sumSpan = h("span", { class: "dim pass-sum" });
    el.replaceChildren(h("span", { class: "dim" }, "GPU ms:"), ...el.passSpans, el.sumSpan);
  }
  const texts = passes.map((p) => `${p.name} ${ms(p.ms)}`);
  texts.forEach((text, i) => setText(el.passSpans[i], text));
  setText(el.sumSpan, `Σ ${gpu.toFixed(2)} · ${whole}`);
  // The line is cut to one row in the bar; the tooltip has all of it.
  const title = `GPU ms: ${texts.join(" ")} · Σ ${gpu.toFixed(2)} · ${whole}\nGPU time of each pass (GL timer queries, ms); the ${whole} include the CPU side and the read-back`;
  if (el.title !== title) el.title = title;
}
