// The contact sheet at 1:1 (one screen pixel per sheet pixel, like the loupe) or zoomed, panned by
// dragging, zoomed with the wheel (about the pointer) or the zoom menu; a click on a cell (or
// Enter on the current cell, which the arrow keys move) picks it. The cells' boxes come from the
// sheet's JSON index (server/batch/sheet.py). Zooms below 1:1 are smoothed, 1:1 and up are
// nearest-neighbour.

import { h } from "./dom.js";
import { deviceRatio, sizeForDevice, snapToDevicePixels } from "./pixel-snap.js";

export const SHEET_ZOOMS = [0.25, 0.5, 1, 2, 4, 8];
const ZOOM_NAMES = { 0.25: "¼×", 0.5: "½×", 1: "1:1", 2: "2×", 4: "4×", 8: "8×" };
const CLICK_SLOP = 3; // CSS px a press may move and still be a click
const KEY_PAN = 48; // device px an arrow key pans by (with Shift)

export class SheetViewer {
  constructor({ onPick, onHover }) {
    this.onPick = onPick; // (cell) a cell clicked or Entered
    this.onHover = onHover; // (cell or null) the cell under the pointer, or the current one
    this.image = null; // ImageBitmap of the sheet
    this.cells = []; // the index's cells, each with box [x, y, w, h]
    this.zoom = 1;
    this.ox = 0; // sheet pixel at the canvas's top-left corner
    this.oy = 0;
    this.current = -1; // the keyboard's cell (an index into cells)
    this.hover = -1;
    this.shift = [0, 0];
    this.canvas = h("canvas", { id: "sheet-canvas", class: "sheet-canvas", "aria-hidden": "true" });
    this.ctx = this.canvas.getContext("2d");
    this.el = h(
      "div",
      {
        id: "sheet-viewport",
        class: "sheet-viewport",
        tabindex: "0",
        role: "application",
        "aria-roledescription": "contact sheet",
        "aria-label": "contact sheet: drag to pan, wheel to zoom; arrow keys pick a cell, Enter opens it",
      },
      this.canvas,
    );
    this.zoomSelect = h(
      "select",
      { id: "sheet-zoom", "aria-label": "sheet zoom", title: "1:1 is one screen pixel per sheet pixel" },
      SHEET_ZOOMS.map((z) => h("option", { value: String(z) }, ZOOM_NAMES[z])),
    );
    this.zoomSelect.value = "1";
    this.zoomSelect.addEventListener("change", () => this.setZoom(Number(this.zoomSelect.value)));
    new ResizeObserver(() => this.layout()).observe(this.el);
    window.addEventListener("resize", () => this.layout());
    this._pointer();
    this._keys();
  }

  /** Show a new sheet at 1:1 from its top-left corner (the title and the column labels). */
  show(image, cells) {
    this.image?.close?.();
    this.image = image;
    this.cells = cells.filter((c) => Array.isArray(c.box));
    this.ox = 0;
    this.oy = 0;
    this.current = -1;
    this.hover = -1;
    this.setZoom(1);
    this.layout();
  }

  /** Zoom to `zoom`, keeping the sheet pixel under (cx, cy) (CSS px in the canvas) in place. */
  setZoom(zoom, cx = null, cy = null) {
    if (!SHEET_ZOOMS.includes(zoom)) return;
    const dpr = deviceRatio();
    const px = cx === null ? this.canvas.width / 2 : cx * dpr;
    const py = cy === null ? this.canvas.height / 2 : cy * dpr;
    const [sx, sy] = [this.ox + px / this.zoom, this.oy + py / this.zoom];
    this.zoom = zoom;
    this.zoomSelect.value = String(zoom);
    if (this.image) {
      this.ox = sx - px / zoom;
      this.oy = sy - py / zoom;
    }
    this.draw(); // the canvas's size does not depend on the zoom: no layout on a wheel tick
  }

  /** The canvas's pixels for the viewport's size, on whole device pixels, then draw. */
  layout() {
    if (!this.el.isConnected || this.el.clientWidth === 0) return;
    sizeForDevice(this.canvas, this.el.clientWidth, this.el.clientHeight);
    this.shift = snapToDevicePixels(this.canvas, this.shift);
    this.draw();
  }

  /** Sheet pixel (fractional) under canvas position (x, y) in CSS px. */
  sheetAt(x, y) {
    const dpr = deviceRatio();
    return [this.ox + (x * dpr) / this.zoom, this.oy + (y * dpr) / this.zoom];
  }

  /** The index of the cell whose box holds canvas position (x, y) in CSS px, or -1. */
  cellAt(x, y) {
    const [sx, sy] = this.sheetAt(x, y);
    return this.cells.findIndex(({ box: [bx, by, bw, bh] }) => sx >= bx && sx < bx + bw && sy >= by && sy < by + bh);
  }

  /** Where the view starts, kept so that some of the sheet stays in sight and, from 1:1 up, on
   * whole device pixels (a sheet pixel is then exactly `zoom` screen pixels). */
  _clamp() {
    if (!this.image) return;
    const viewW = this.canvas.width / this.zoom;
    const viewH = this.canvas.height / this.zoom;
    const keep = 32 / this.zoom;
    this.ox = Math.min(this.image.width - keep, Math.max(keep - viewW, this.ox));
    this.oy = Math.min(this.image.height - keep, Math.max(keep - viewH, this.oy));
    if (this.zoom >= 1) {
      this.ox = Math.round(this.ox * this.zoom) / this.zoom;
      this.oy = Math.round(this.oy * this.zoom) / this.zoom;
    }
  }

  draw() {
    const ctx = this.ctx;
    const { width, height } = this.canvas;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.fillStyle = "#101216";
    ctx.fillRect(0, 0, width, height);
    if (!this.image) return;
    this._clamp();
    ctx.imageSmoothingEnabled = this.zoom < 1;
    ctx.setTransform(this.zoom, 0, 0, this.zoom, -this.ox * this.zoom, -this.oy * this.zoom);
    ctx.drawImage(this.image, 0, 0);
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    const mark = (i, colour) => {
      const cell = this.cells[i];
      if (!cell) return;
      const [x, y, w, h] = cell.box;
      ctx.strokeStyle = colour;
      ctx.lineWidth = 2;
      ctx.strokeRect((x - this.ox) * this.zoom - 1, (y - this.oy) * this.zoom - 1, w * this.zoom + 2, h * this.zoom + 2);
    };
    // 2 screen pixels around the cell, in the gap between cells: the cell's own pixels stay as
    // rendered.
    if (this.hover >= 0 && this.hover !== this.current) mark(this.hover, "#ffffff80");
    if (this.current >= 0) mark(this.current, "#ffd76a");
  }

  _local(e) {
    const box = this.canvas.getBoundingClientRect();
    return [e.clientX - box.left, e.clientY - box.top];
  }

  _pointer() {
    const el = this.el;
    let press = null;
    el.addEventListener("pointerdown", (e) => {
      if (e.button !== 0) return;
      el.setPointerCapture(e.pointerId);
      press = { x: e.clientX, y: e.clientY, ox: this.ox, oy: this.oy, moved: false };
      el.classList.add("dragging");
    });
    el.addEventListener("pointermove", (e) => {
      if (press) {
        const dx = e.clientX - press.x;
        const dy = e.clientY - press.y;
        press.moved ||= Math.hypot(dx, dy) >= CLICK_SLOP;
        if (press.moved) {
          const per = deviceRatio() / this.zoom; // sheet pixels per CSS pixel
          this.ox = press.ox - dx * per;
          this.oy = press.oy - dy * per;
          this.draw();
        }
        return;
      }
      const i = this.cellAt(...this._local(e));
      if (i !== this.hover) {
        this.hover = i;
        this.draw();
        this.onHover?.(this.cells[i] ?? null);
      }
    });
    const end = (e) => {
      if (!press) return;
      const click = !press.moved;
      press = null;
      el.classList.remove("dragging");
      if (!click || e.type !== "pointerup") return;
      const i = this.cellAt(...this._local(e));
      if (i >= 0) this._pick(i);
    };
    el.addEventListener("pointerup", end);
    el.addEventListener("pointercancel", end);
    el.addEventListener("pointerleave", () => {
      if (this.hover < 0) return;
      this.hover = -1;
      this.draw();
      this.onHover?.(this.cells[this.current] ?? null);
    });
    el.addEventListener(
      "wheel",
      (e) => {
        e.preventDefault();
        const i = SHEET_ZOOMS.indexOf(this.zoom) + (e.deltaY < 0 ? 1 : -1);
        const next = SHEET_ZOOMS[Math.min(SHEET_ZOOMS.length - 1, Math.max(0, i))];
        if (next !== this.zoom) this.setZoom(next, ...this._local(e));
      },
      { passive: false },
    );
  }

  _keys() {
    this.el.addEventListener("keydown", (e) => {
      if (e.ctrlKey || e.metaKey || e.altKey) return;
      const steps = { ArrowLeft: [-1, 0], ArrowRight: [1, 0], ArrowUp: [0, -1], ArrowDown: [0, 1] };
      const zooms = { "+": 1, "=": 1, "-": -1 };
      if (steps[e.key] && e.shiftKey) {
        const [dx, dy] = steps[e.key];
        this.ox += (dx * KEY_PAN) / this.zoom;
        this.oy += (dy * KEY_PAN) / this.zoom;
        this.draw();
      } else if (steps[e.key] && this.cells.length) {
        this._moveCurrent(...steps[e.key]);
      } else if (e.key === "Enter" && this.current >= 0) {
        this._pick(this.current);
      } else if (zooms[e.key]) {
        const i = SHEET_ZOOMS.indexOf(this.zoom) + zooms[e.key];
        this.setZoom(SHEET_ZOOMS[Math.min(SHEET_ZOOMS.length - 1, Math.max(0, i))]);
      } else if (e.key === "0") {
        this.setZoom(1);
      } else {
        return;
      }
      e.preventDefault();
    });
  }

  /** Move the keyboard's cell by (dc, dr) columns and rows and bring it into view. */
  _moveCurrent(dc, dr) {
    const at = this.cells[this.current] ?? this.cells[0];
    const col = at.col + (this.current < 0 ? 0 : dc);
    const row = at.row + (this.current < 0 ? 0 : dr);
    const next = this.cells.find((c) => c.col === col && c.row === row);
    if (next) this.current = this.cells.indexOf(next);
    else if (this.current < 0) this.current = 0;
    const [x, y, w, h] = this.cells[this.current].box;
    const viewW = this.canvas.width / this.zoom;
    const viewH = this.canvas.height / this.zoom;
    const margin = 8 / this.zoom;
    if (x - margin < this.ox) this.ox = x - margin;
    else if (x + w + margin > this.ox + viewW) this.ox = x + w + margin - viewW;
    if (y - margin < this.oy) this.oy = y - margin;
    else if (y + h + margin > this.oy + viewH) this.oy = y + h + margin - viewH;
    this.draw();
    this.onHover?.(this.cells[this.current]);
  }

  _pick(i) {
    this.current = i;
    this.draw();
    this.onPick?.(this.cells[i]);
  }
}
