// The inspect bar under the preview's toolbar: compare with a reference,
// the loupe (1:1 and zoomed), the pixel probe, each pass's GPU time, Shadertoy's u_mouse and
// u_frame in the stream state, and the editor's "new" file button. main.js calls installInspect
// once; the bar wraps onto more lines rather than clip.

import { CompareView, MODES } from "./compare.js";
import { h } from "./dom.js";
import { Loupe, ZOOMS } from "./loupe.js";
import { NewShaderFile } from "./new-shader.js";
import { showPassTimes } from "./pass-times.js";
import { PixelProbe } from "./probe.js";
import { ShadertoyInput } from "./shadertoy-input.js";

const MODE_NAMES = { side: "side by side", wipe: "wipe", diff: "difference" };

export function installInspect({ preview, doc, live, tabs, editor, catalogue, targetSelect, timeline, stageBar, openFile, sheetButton }) {
  const getTarget = () => targetSelect.value || "final";
  const getTime = () => timeline.time ?? 0;
  const refSelect = h("select", { id: "compare-ref", "aria-label": "compare with" });
  const modeButtons = MODES.map((mode) =>
    h("button", { class: "tool", dataset: { mode }, "aria-pressed": String(mode === "wipe"), disabled: true }, MODE_NAMES[mode]),
  );
  const zoomSelect = h(
    "select",
    { id: "loupe-zoom", "aria-label": "zoomed view", title: "A loupe over the preview: 1:1 or zoomed, nearest-neighbour; drag inside it to pan" },
    h("option", { value: "0" }, "off"),
    ...ZOOMS.map((z) => h("option", { value: String(z) }, z === 1 ? "1:1" : `${z}×`)),
  );
  const compareStatus = h("span", { id: "compare-status", class: "dim small compare-status" });
  const probeOut = h("output", { id: "probe-readout", class: "probe-readout small", "aria-live": "off" });
  const passTimes = h("div", { id: "pass-times", class: "pass-times small" });
  const bar = h(
    "div",
    { id: "inspect-bar", class: "inspect-bar", role: "toolbar", "aria-label": "inspect" },
    h("label", { class: "inline", title: "Compare the frame on screen with a reference" }, h("span", {}, "compare"), refSelect),
    h("div", { class: "seg", role: "group", "aria-label": "compare mode" }, ...modeButtons),
    h("div", { class: "spacer" }),
    sheetButton,
    // Readouts in one line of a fixed height (cut with an ellipsis, the whole text in the
    // tooltip): a text that wrapped would push the preview down while the pointer moves. The
    // probe's readout lies over the preview, away from the pointer.
    h("div", { class: "inspect-readouts" }, h("label", { class: "inline" }, h("span", {}, "zoom"), zoomSelect), compareStatus, passTimes),
  );
  stageBar.after(bar);
  preview.el.append(probeOut);
  preview.el.addEventListener("pointermove", (e) => {
    const bottom = preview.el.getBoundingClientRect().bottom;
    probeOut.classList.toggle("high", bottom - e.clientY < 64);
  });

  const compare = new CompareView({ preview, doc, getTarget, getTime, statusEl: compareStatus });
  const probe = new PixelProbe({ preview, doc, getTarget, getTime, readoutEl: probeOut });
  const loupe = new Loupe({ preview, onProbe: (x, y) => probe.show(x, y) });
  loupe.onZoom = (z) => (zoomSelect.value = String(z));
  const shadertoy = new ShadertoyInput({ preview, doc, onChange: () => live.changed() });
  live.extraState = () => shadertoy.state();
  const newFile = new NewShaderFile({ doc, tabs, editor, catalogue, anchor: openFile });

  const fillReferences = () => {
    const keep = refSelect.value;
    const targets = [...targetSelect.options].map((o) => o.value);
    refSelect.replaceChildren(
      h("option", { value: "" }, "off"),
      h("option", { value: "saved" }, "saved preset"),
      h("option", { value: "golden" }, "golden image"),
      ...targets.map((t) => h("option", { value: `target:${t}` }, `target ${t}`)),
    );
    refSelect.value = [...refSelect.options].some((o) => o.value === keep) ? keep : "";
    if (refSelect.value !== compare.reference) choose();
  };
  const choose = () => {
    compare.setReference(refSelect.value);
    for (const b of modeButtons) b.disabled = !compare.active;
    if (!compare.active) compareStatus.textContent = "";
  };
  refSelect.addEventListener("change", choose);
  for (const b of modeButtons) {
    b.addEventListener("click", () => {
      compare.setMode(b.dataset.mode);
      for (const other of modeButtons) other.setAttribute("aria-pressed", String(other === b));
    });
  }
  zoomSelect.addEventListener("change", () => loupe.setZoom(Number(zoomSelect.value)));
  new MutationObserver(fillReferences).observe(targetSelect, { childList: true });
  fillReferences();
  preview.el.addEventListener("painted", (e) => showPassTimes(passTimes, e.detail.meta));
  return { compare, probe, loupe, shadertoy, newFile };
}
