// Look closely: a loupe over the preview's corner showing the frame at 1:1 or zoomed (2x-16x),
// nearest-neighbour (CSS image-rendering: pixelated, no smoothing), panned by dragging inside
// it (the wheel over it zooms). It copies pixels of the preview's canvas, which holds the PNG the
// server sent: what it shows is exactly what was rendered, pixel for pixel.
//
// "1:1" means one screen (device) pixel per image pixel, times the zoom, at any device pixel
// ratio: the canvas holds SIZE x devicePixelRatio pixels, is drawn at SIZE CSS pixels inside its
// border (content-box, so the border does not squeeze it) and sits on whole device pixels
// (pixel-snap.js), so the browser copies it to the screen without resampling.

import { h } from "./dom.js";
import { deviceRatio, sizeForDevice, snapToDevicePixels } from "./pixel-snap.js";

export const ZOOMS = [1, 2, 4, 8, 16];
const SIZE = 256; // the loupe's side in CSS pixels

export class Loupe {
  constructor({ preview, onProbe }) {
    this.preview = preview;
    this.onProbe = onProbe; // (x, y) image pixel under the cursor, or null
    this.zoom = 0; // 0: hidden
    this.cx = null; // image pixel at the loupe's centre
    this.cy = null;
    this.canvas = h("canvas", {
      class: "loupe",
      "aria-label": "zoomed view: drag to pan, wheel to zoom",
      title: "Drag to pan, wheel to zoom",
    });
    this.canvas.hidden = true;
    this.ctx = this.canvas.getContext("2d");
    this.shift = [0, 0]; // CSS px the canvas is moved by to sit on whole device pixels
    preview.el.append(this.canvas);
    preview.el.addEventListener("painted", () => this.draw());
    // The area moved or resized, or the device pixel ratio changed (browser zoom): line up again.
    new ResizeObserver(() => this.layout()).observe(preview.el);
    window.addEventListener("resize", () => this.layout());
    this._events();
  }

  setZoom(zoom) {
    this.zoom = ZOOMS.includes(zoom) ? zoom : 0;
    this.canvas.hidden = this.zoom === 0;
    this.canvas.dataset.zoom = String(this.zoom);
    this.layout();
  }

  /** The canvas's pixels for this ratio, its CSS size, and its place on whole device pixels. */
  layout() {
    if (!this.zoom) return;
    sizeForDevice(this.canvas, SIZE, SIZE);
    this.shift = snapToDevicePixels(this.canvas, this.shift, { anchor: "right" });
    this.draw();
  }

  /** Image pixel at loupe canvas position (px, py) in CSS pixels (inside its border). */
  pixelAt(px, py) {
    const [x0, y0] = this._origin();
    const per = deviceRatio() / this.zoom; // image pixels per CSS pixel
    return [Math.floor(x0 + px * per), Math.floor(y0 + py * per)];
  }

  _origin() {
    const frame = this.preview.canvas;
    if (this.cx === null) {
      this.cx = frame.width / 2;
      this.cy = frame.height / 2;
    }
    const span = this.canvas.width / this.zoom;
    return [Math.round(this.cx - span / 2), Math.round(this.cy - span / 2)];
  }

  draw() {
    if (!this.zoom) return;
    const frame = this.preview.canvas;
    const side = this.canvas.width;
    const [x0, y0] = this._origin();
    const n = Math.ceil(side / this.zoom); // image pixels across (the last may be cut)
    const ctx = this.ctx;
    ctx.imageSmoothingEnabled = false;
    ctx.fillStyle = "#101216";
    ctx.fillRect(0, 0, side, side);
    ctx.drawImage(frame, x0, y0, n, n, 0, 0, n * this.zoom, n * this.zoom);
    if (this.zoom >= 8) {
      // Pixel grid: each image pixel is one cell.
      ctx.strokeStyle = "#0006";
      ctx.lineWidth = 1;
      ctx.beginPath();
      for (let i = 0; i <= n; i++) {
        ctx.moveTo(i * this.zoom + 0.5, 0);
        ctx.lineTo(i * this.zoom + 0.5, side);
        ctx.moveTo(0, i * this.zoom + 0.5);
        ctx.lineTo(side, i * this.zoom + 0.5);
      }
      ctx.stroke();
    }
  }

  _events() {
    const c = this.canvas;
    let drag = null;
    const local = (e) => {
      const box = c.getBoundingClientRect();
      return [e.clientX - box.left - c.clientLeft, e.clientY - box.top - c.clientTop];
    };
    c.addEventListener("pointerdown", (e) => {
      e.stopPropagation(); // panning the loupe is not orbiting the camera
      e.preventDefault();
      c.setPointerCapture(e.pointerId);
      drag = { x: e.clientX, y: e.clientY, cx: this.cx, cy: this.cy };
    });
    c.addEventListener("pointermove", (e) => {
      e.stopPropagation();
      if (drag) {
        const scale = deviceRatio() / this.zoom; // image pixels per CSS pixel
        this.cx = drag.cx - (e.clientX - drag.x) * scale;
        this.cy = drag.cy - (e.clientY - drag.y) * scale;
        this.draw();
      }
      this.onProbe?.(...this.pixelAt(...local(e)));
    });
    const end = (e) => {
      e.stopPropagation();
      drag = null;
    };
    c.addEventListener("pointerup", end);
    c.addEventListener("pointercancel", end);
    c.addEventListener("pointerleave", () => this.onProbe?.(null, null));
    c.addEventListener(
      "wheel",
      (e) => {
        e.stopPropagation(); // not a camera zoom
        e.preventDefault();
        const i = ZOOMS.indexOf(this.zoom) + (e.deltaY < 0 ? 1 : -1);
        this.setZoom(ZOOMS[Math.min(ZOOMS.length - 1, Math.max(0, i))]);
        this.onZoom?.(this.zoom);
      },
      { passive: false },
    );
  }
}
