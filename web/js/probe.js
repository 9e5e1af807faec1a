// The pixel probe: under the cursor (over the preview or the loupe), the value of the target on
// screen, read from the PNG the server sent, so 8-bit: a colour in 0..255 and 0..1 (±1/510), a
// normal as n = 2c - 1, depth as the grey the inspector stretches it to. A click (without a drag)
// asks the server for the exact stored value (POST /api/render?format=json-probe): the float of a
// float target, the normal vector, the G-buffer's depth (0..1 near to far, and in scene units).

import { describeError } from "./api.js";

const f3 = (v) => v.toFixed(3);

/** The text for an 8-bit sample [r, g, b] of `target` at (x, y). */
export function describeSample(target, x, y, [r, g, b]) {
  const unit = [r, g, b].map((c) => c / 255);
  const at = `x ${x} y ${y}`;
  if (target === "normal") {
    const n = unit.map((c) => 2 * c - 1);
    return `${at} · n = (${n.map(f3).join(", ")}) ±0.004 · rgb ${r} ${g} ${b} · 8-bit PNG; click for the float`;
  }
  if (target === "depth") {
    return `${at} · grey ${r} (depth stretched over the mesh for display) · click for the stored depth`;
  }
  return `${at} · rgb ${r} ${g} ${b} · (${unit.map(f3).join(", ")}) · 8-bit PNG, ±1/510`;
}

/** The text for the server's json-probe answer. */
export function describeExact(reply) {
  const at = `x ${reply.x} y ${reply.y}`;
  const v = reply.rgba.map((c) => c.toPrecision(6));
  if (reply.normal) return `${at} · exact: n = (${reply.normal.map((c) => c.toFixed(5)).join(", ")}) (float32)`;
  if (reply.depth !== undefined) {
    return `${at} · exact: depth ${reply.depth.toPrecision(6)} of near→far, ${reply.view_depth.toPrecision(6)} scene units (float32)`;
  }
  const bytes = reply.precision === "8-bit" ? ` = ${reply.rgba.slice(0, 3).map((c) => Math.round(c * 255)).join(" ")}/255` : "";
  return `${at} · exact: rgba (${v.join(", ")})${bytes} (${reply.precision})`;
}

export class PixelProbe {
  constructor({ preview, doc, getTarget, getTime, readoutEl }) {
    this.preview = preview;
    this.doc = doc;
    this.getTarget = getTarget;
    this.getTime = getTime;
    this.el = readoutEl;
    this.last = null; // {x, y, rgb, text}: the tests read it
    this.exact = null;
    // On the preview element, not the canvas: the camera captures the pointer there, and the
    // compare view's canvas may lie over the frame.
    const area = preview.el;
    area.addEventListener("pointermove", (e) => this.show(...this.pixelOf(e)));
    area.addEventListener("pointerleave", () => this.show(null, null));
    let down = null;
    area.addEventListener("pointerdown", (e) => (down = [e.clientX, e.clientY]));
    area.addEventListener("pointerup", (e) => {
      const [x, y] = this.pixelOf(e);
      if (down && x !== null && Math.hypot(e.clientX - down[0], e.clientY - down[1]) < 3) this.probeExact(x, y);
      down = null;
    });
  }

  /** The image pixel under a pointer event, or [null, null] off the preview's canvas. */
  pixelOf(e) {
    const frame = this.preview.canvas;
    const box = frame.getBoundingClientRect();
    const x = Math.floor(((e.clientX - box.left) * frame.width) / box.width);
    const y = Math.floor(((e.clientY - box.top) * frame.height) / box.height);
    if (x < 0 || y < 0 || x >= frame.width || y >= frame.height) return [null, null];
    return [x, y];
  }

  show(x, y) {
    if (x === null || !this.preview.lastMeta) {
      if (!this.exact) this.el.textContent = "";
      return;
    }
    const frame = this.preview.canvas;
    if (x < 0 || y < 0 || x >= frame.width || y >= frame.height) return;
    const [r, g, b] = this.preview.ctx.getImageData(x, y, 1, 1).data;
    const target = this.preview.lastMeta.target || this.getTarget();
    const text = describeSample(target, x, y, [r, g, b]);
    this.last = { x, y, rgb: [r, g, b], target, text };
    this.exact = null;
    this.el.textContent = text;
    this.el.title = text;
  }

  async probeExact(x, y) {
    const target = this.preview.lastMeta?.target || this.getTarget();
    const url = `/api/render?format=json-probe&x=${x}&y=${y}&target=${encodeURIComponent(target)}&time=${this.getTime()}`;
    this.el.textContent = `x ${x} y ${y} · asking the server for the exact value…`;
    try {
      const reply = await fetch(url, {
        method: "POST",
        headers: { "Content-Type": "application/json" },
        body: JSON.stringify(this.doc.preset),
      });
      const body = await reply.json();
      const text = reply.ok ? describeExact(body) : `probe failed: ${describeError(reply.status, body.detail)}`;
      this.exact = reply.ok ? body : null;
      this.el.textContent = text;
      this.el.title = text;
    } catch (err) {
      this.el.textContent = `probe failed: ${err.message}`;
    }
  }
}
