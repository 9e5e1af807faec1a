// Look closely: a loupe over the preview's corner showing the frame at 1:1 or zoomed (2x-16x),
// nearest-neighbour (CSS image-rendering: pixelated, no smoothing), panned by dragging inside
// it (the wheel over it zooms). It copies pixels of the preview's canvas, which holds the PNG the
// server sent: what it shows is exactly what was rendered, pixel for pixel.

import { h } from "./dom.js";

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
      width: SIZE,
      height: SIZE,
      "aria-label": "zoomed view: drag to pan, wheel to zoom",
      title: "Drag to pan, wheel to zoom",
    });
    this.canvas.hidden = true;
    this.ctx = this.canvas.getContext("2d");
    preview.el.append(this.canvas);
    preview.el.addEventListener("painted", () => this.draw());
    this._events();
  }

  setZoom(zoom) {
    this.zoom = ZOOMS.includes(zoom) ? zoom : 0;
    this.canvas.hidden = this.zoom === 0;
    this.canvas.dataset.zoom = String(this.zoom);
    this.draw();
  }

  /** Image pixel at loupe canvas position (px, py) in CSS pixels. */
  pixelAt(px, py) {
    const [x0, y0] = this._origin();
    return [Math.floor(x0 + px / this.zoom), Math.floor(y0 + py / this.zoom)];
  }

  _origin() {
    const frame = this.preview.canvas;
    if (this.cx === null) {
      this.cx = frame.width / 2;
      this.cy = frame.height / 2;
    }
    const span = SIZE / this.zoom;
    return [Math.round(this.cx - span / 2), Math.round(this.cy - span / 2)];
  }

  draw() {
    if (!this.zoom) return;
    const frame = this.preview.canvas;
    const [x0, y0] = this._origin();
    const span = SIZE / this.zoom;
    const ctx = this.ctx;
    ctx.imageSmoothingEnabled = false;
    ctx.fillStyle = "#101216";
    ctx.fillRect(0, 0, SIZE, SIZE);
    ctx.drawImage(frame, x0, y0, span, span, 0, 0, SIZE, SIZE);
    if (this.zoom >= 8) {
      // Pixel grid: each image pixel is one cell.
      ctx.strokeStyle = "#0006";
      ctx.lineWidth = 1;
      ctx.beginPath();
      for (let i = 0; i <= span; i++) {
        ctx.moveTo(i * this.zoom + 0.5, 0);
        ctx.lineTo(i * this.zoom + 0.5, SIZE);
        ctx.moveTo(0, i * this.zoom + 0.5);
        ctx.lineTo(SIZE, i * this.zoom + 0.5);
      }
      ctx.stroke();
    }
  }

  _events() {
    const c = this.canvas;
    let drag = null;
    const local = (e) => {
      const box = c.getBoundingClientRect();
      return [((e.clientX - box.left) * SIZE) / box.width, ((e.clientY - box.top) * SIZE) / box.height];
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
        const box = c.getBoundingClientRect();
        const scale = SIZE / box.width / this.zoom;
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
