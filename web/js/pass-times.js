// Per-pass GPU times in the pass inspector: the frame's metadata carries `passes`
// ([{name, ms}], GL timer queries around the scene pass, the G-buffer and every plan pass), shown
// beside the whole frame's render and PNG times; the target on view is marked.

import { h } from "./dom.js";

export function showPassTimes(el, meta) {
  const passes = Array.isArray(meta?.passes) ? meta.passes : [];
  const gpu = passes.reduce((sum, p) => sum + (typeof p.ms === "number" ? p.ms : 0), 0);
  const items = passes.map((p) =>
    h(
      "span",
      { class: p.name === meta.target ? "pass-time on" : "pass-time", dataset: { pass: p.name } },
      `${p.name} ${typeof p.ms === "number" ? p.ms.toFixed(2) : "–"}`,
    ),
  );
  const whole = `frame: render ${meta?.render_ms ?? "–"} ms, png ${meta?.encode_ms ?? "–"} ms`;
  el.replaceChildren(h("span", { class: "dim" }, "GPU ms:"), ...items, h("span", { class: "dim" }, `Σ ${gpu.toFixed(2)} · ${whole}`));
  const line = passes.map((p) => `${p.name} ${typeof p.ms === "number" ? p.ms.toFixed(2) : "–"}`).join(" ");
  // The line is cut to one row in the bar; the tooltip has all of it.
  el.title = `GPU ms: ${line} · Σ ${gpu.toFixed(2)} · ${whole}\nGPU time of each pass (GL timer queries, ms); the ${whole} include the CPU side and the read-back`;
}
