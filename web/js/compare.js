// Compare: the frame on screen against a reference, side by side, as a wipe (a draggable divider:
// the reference right of it) or as the difference judged as `toonlab regress` judges it
// (image-rule.js in a worker: verdicts.js; by the preset's tolerance: tolerance.js). References:
// the saved preset's render (GET /api/presets/{name}.png), its golden image
// (GET /api/presets/{name}/golden.png) or another target of the same state (POST /api/render).
// The reference is drawn on its own canvas laid exactly over (or beside) the preview's canvas.

import { describeError } from "./api.js";
import { h } from "./dom.js";
import { decodePng } from "./png-image.js";
import { DEFAULT_TOLERANCE, describeOverrides, presetTolerance } from "./tolerance.js";
import { Verdicts } from "./verdicts.js";

export const MODES = ["side", "wipe", "diff"];

export class CompareView {
  constructor({ preview, doc, getTarget, getTime, statusEl }) {
    this.preview = preview;
    this.doc = doc;
    this.getTarget = getTarget;
    this.getTime = getTime;
    this.statusEl = statusEl;
    this.reference = ""; // "", "saved", "golden" or "target:NAME"
    this.mode = "wipe";
    this.wipe = 0.5; // the divider, as a fraction of the image's width
    this.refImage = null; // ImageData of the reference
    this.refKey = ""; // what refImage shows (reference + state for a target)
    this.fetching = null;
    this.result = null; // the last compareImages result (less its image), for the tests
    this.diffImage = null; // its difference image
    this.verdicts = new Verdicts();
    this.tolerance = null; // {name, tolerance, reason, problem}: the preset's, once fetched
    this.toleranceFor = ""; // the preset whose tolerance is fetched or asked for
    this.canvas = h("canvas", { class: "compare-ref", "aria-label": "reference image" });
    this.canvas.hidden = true;
    this.divider = h("div", {
      class: "wipe-divider",
      role: "slider",
      tabindex: "0",
      "aria-label": "wipe position",
      "aria-valuemin": "0",
      "aria-valuemax": "100",
      title: "Drag: current render on the left, the reference on the right (←/→ move it)",
    });
    this.divider.hidden = true;
    preview.el.append(this.canvas, this.divider);
    this._dividerEvents();
    const fitted = preview.onFit;
    preview.onFit = () => {
      fitted?.();
      this.layout();
    };
    new ResizeObserver(() => this.layout()).observe(preview.el);
    preview.el.addEventListener("painted", () => this.update());
    doc.addEventListener("load", () => this._invalidate());
  }

  get active() {
    return this.reference !== "";
  }

  setReference(reference) {
    this.reference = reference;
    this._invalidate();
    this.preview.fit(); // back to the whole area (side by side halves it); calls layout()
  }

  setMode(mode) {
    if (!MODES.includes(mode)) return;
    this.mode = mode;
    this.preview.fit();
    this.draw();
  }

  _invalidate() {
    this.refImage = null;
    this.refKey = "";
    this.result = null;
    this.diffImage = null;
    this.layout();
    this.update();
  }

  /** What the reference image depends on: the saved file and golden only on the preset's
   * name; another target on the whole state. */
  _key() {
    if (this.reference.startsWith("target:")) {
      return `${this.reference}|${JSON.stringify(this.doc.preset)}|${this.getTime()}`;
    }
    return `${this.reference}|${this.doc.name}`;
  }

  async update() {
    if (!this.active || !this.doc.preset) return;
    const key = this._key();
    if (this.toleranceFor !== this.doc.name) this._fetchTolerance(this.doc.name);
    if (key !== this.refKey && !this.fetching) {
      this.fetching = this._fetch(key).finally(() => {
        this.fetching = null;
        this.update(); // draws it, or fetches again if the state moved on meanwhile
      });
    }
    this.draw();
  }

  /** The tolerance regress judges this preset by (never fails: the defaults, and why). */
  async _fetchTolerance(name) {
    this.toleranceFor = name; // asked once per preset opened
    const found = await presetTolerance(name);
    if (this.toleranceFor !== name) return; // another preset opened meanwhile
    this.tolerance = { name, ...found };
    this.draw();
  }

  async _fetch(key) {
    const ref = this.reference;
    const name = encodeURIComponent(this.doc.name);
    let reply;
    try {
      if (ref === "saved") reply = await fetch(`/api/presets/${name}.png`);
      else if (ref === "golden") reply = await fetch(`/api/presets/${name}/golden.png`);
      else {
        const target = encodeURIComponent(ref.slice("target:".length));
        reply = await fetch(`/api/render?target=${target}&time=${this.getTime()}`, {
          method: "POST",
          headers: { "Content-Type": "application/json" },
          body: JSON.stringify(this.doc.preset),
        });
      }
      if (ref !== this.reference) return;
      if (!reply.ok) {
        let detail = reply.statusText;
        try {
          detail = (await reply.json()).detail ?? detail;
        } catch {
          /* not JSON */
        }
        this.refImage = null;
        this.refKey = key;
        this._say(`No reference: ${describeError(reply.status, detail)}`);
        return;
      }
      this.refImage = await decodePng(await reply.blob());
      this.refKey = key;
    } catch (err) {
      this.refImage = null;
      this.refKey = key; // not asked again until the state changes
      this._say(`No reference: ${err.message}`);
    }
  }

  /** Lay the reference canvas over (wipe, diff) or beside (side) the preview's canvas. */
  layout() {
    const frame = this.preview.canvas;
    const on = this.active;
    this.canvas.hidden = !on;
    this.divider.hidden = !(on && this.mode === "wipe");
    this.preview.el.classList.toggle("compare-side", on && this.mode === "side");
    if (!on) return;
    const area = this.preview.el;
    if (this.mode === "side") {
      // Both images side by side, each as large as half the area allows (at most 2x).
      const pad = 24;
      const s = Math.min((area.clientWidth - pad) / 2 / frame.width, (area.clientHeight - pad) / frame.height, 2);
      if (s > 0) {
        frame.style.width = `${Math.floor(frame.width * s)}px`;
        frame.style.height = `${Math.floor(frame.height * s)}px`;
      }
      this.canvas.style.cssText = `width:${frame.style.width};height:${frame.style.height}`;
      return;
    }
    const box = frame.getBoundingClientRect();
    const outer = area.getBoundingClientRect();
    const left = box.left - outer.left;
    const top = box.top - outer.top;
    this.canvas.style.cssText =
      `position:absolute;left:${left}px;top:${top}px;width:${box.width}px;height:${box.height}px`;
    this.canvas.style.clipPath = this.mode === "wipe" ? `inset(0 0 0 ${this.wipe * 100}%)` : "";
    this.divider.style.cssText =
      `left:${left + box.width * this.wipe}px;top:${top}px;height:${box.height}px`;
    this.divider.setAttribute("aria-valuenow", String(Math.round(this.wipe * 100)));
  }

  /** Draw the reference (side, wipe) or the last difference (diff), and judge the frame. */
  draw() {
    if (!this.active) return;
    const ref = this.refImage;
    if (!ref) {
      if (!this.fetching) return;
      this._say("Loading the reference…");
      return;
    }
    this._show(this.mode === "diff" && this.diffImage ? this.diffImage : ref);
    this.layout();
    this._judge(ref);
  }

  /** Regress's verdict on the frame on screen (in a worker): the status line, the difference. */
  async _judge(ref) {
    const frame = this.preview.canvas;
    const current = this.preview.ctx.getImageData(0, 0, frame.width, frame.height);
    const own = this.tolerance?.name === this.doc.name ? this.tolerance : null;
    const tolerance = own ? own.tolerance : DEFAULT_TOLERANCE;
    const key = this.refKey;
    const draft = this.preview.lastMeta?.draft;
    const result = await this.verdicts.judge(current, ref, tolerance);
    // Dropped when a newer frame replaced it or the reference changed meanwhile.
    if (!result || !this.active || key !== this.refKey || ref !== this.refImage) return;
    this.result = { ...result, diff: undefined };
    this.diffImage = new ImageData(result.diff, result.width, result.height);
    if (this.mode === "diff") this._show(this.diffImage);
    this._say(verdictText(result, tolerance, own, this.mode, draft));
  }

  _show(image) {
    if (this.canvas.width !== image.width || this.canvas.height !== image.height) {
      this.canvas.width = image.width;
      this.canvas.height = image.height;
    }
    this.canvas.getContext("2d").putImageData(image, 0, 0);
  }

  _say(text) {
    this.statusEl.textContent = text;
    this.statusEl.title = text;
  }

  _dividerEvents() {
    const move = (clientX) => {
      const box = this.preview.canvas.getBoundingClientRect();
      this.wipe = Math.min(1, Math.max(0, (clientX - box.left) / box.width));
      this.layout();
    };
    this.divider.addEventListener("pointerdown", (e) => {
      e.stopPropagation(); // not an orbit
      e.preventDefault();
      this.divider.setPointerCapture(e.pointerId);
      const onMove = (ev) => move(ev.clientX);
      const onUp = () => {
        this.divider.removeEventListener("pointermove", onMove);
        this.divider.removeEventListener("pointerup", onUp);
      };
      this.divider.addEventListener("pointermove", onMove);
      this.divider.addEventListener("pointerup", onUp);
    });
    this.divider.addEventListener("keydown", (e) => {
      if (e.key !== "ArrowLeft" && e.key !== "ArrowRight") return;
      e.stopPropagation();
      e.preventDefault();
      this.wipe = Math.min(1, Math.max(0, this.wipe + (e.key === "ArrowLeft" ? -0.05 : 0.05)));
      this.layout();
    });
  }
}

const pct = (x) => `${(x * 100).toFixed(2)} %`;

/** The status line: the verdict, which detectors failed and why, the figures, the tolerance. */
function verdictText(r, t, own, mode, draft) {
  const parts = [
    r.passed
      ? "passes as regress judges it"
      : `fails as regress judges it: ${r.failed.map((f) => f.text).join("; ")}`,
    `${r.differing} px (${pct(r.fraction)}) outside the other image's 3×3 neighbourhood` +
      (r.largestCluster === null ? "" : `, largest run ${r.largestCluster} px`),
    `local mean moved ${r.lowpassPeak.toFixed(1)}/255 at most, past ${t.lowpass_level}/255 on ${pct(r.lowpassFraction)}`,
  ];
  if (mode === "diff") parts.push("red: outside, yellow: the largest run, blue: the local mean moved");
  if (own?.reason) parts.push(`this preset's own tolerance (${describeOverrides(own.tolerance)}): ${own.reason}`);
  if (own?.problem) parts.push(`regress's default tolerance: ${own.problem}`);
  if (draft) parts.push("the frame is a draft (no MSAA)");
  return parts.join(" · ");
}
