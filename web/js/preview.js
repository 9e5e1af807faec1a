// The preview: paints PNG frames onto a canvas, keeps the last good one up (marked stale) when a
// state fails, and measures what a person feels: frames painted per second and the latency from
// a change to its frame on screen. The numbers are also kept in `stats` for the benchmark
// (bench/browser_latency.py) and the tests.

import { setText } from "./dom.js";

const FPS_WINDOW_MS = 1000;

export class Preview {
  constructor({ element, canvas, statusEl, fpsEl, latencyEl, serverEl }) {
    this.el = element;
    this.canvas = canvas;
    this.ctx = canvas.getContext("2d", { alpha: false });
    this.statusEl = statusEl;
    this.fpsEl = fpsEl;
    this.latencyEl = latencyEl;
    this.serverEl = serverEl;
    this.lastBlob = null;
    this.lastMeta = null;
    this.painted = []; // performance.now() of recent paints, for fps
    this.stats = { frames: 0, latencies: [], lastLatency: null, log: [] };
    this.statusClick = null;
    statusEl.addEventListener("click", () => this.statusClick?.());
    setInterval(() => this._showFps(), 250);
    new ResizeObserver(() => this.fit()).observe(element);
  }

  /** Show the image as large as the area allows (up to 2x), keeping its aspect. */
  fit() {
    const pad = 16;
    const s = Math.min(
      (this.el.clientWidth - pad) / this.canvas.width,
      (this.el.clientHeight - pad) / this.canvas.height,
      2,
    );
    if (!(s > 0)) return;
    this.canvas.style.width = `${Math.floor(this.canvas.width * s)}px`;
    this.canvas.style.height = `${Math.floor(this.canvas.height * s)}px`;
    this.onFit?.();
  }

  /** Draw one frame; resolves once it is on the canvas (then the stream may ack it). */
  async paint(blob, meta, sentAt) {
    const bitmap = await createImageBitmap(blob);
    try {
      if (this.canvas.width !== bitmap.width || this.canvas.height !== bitmap.height) {
        this.canvas.width = bitmap.width;
        this.canvas.height = bitmap.height;
        this.fit();
      }
      this.ctx.drawImage(bitmap, 0, 0);
    } finally {
      bitmap.close();
    }
    const now = performance.now();
    this.lastBlob = blob;
    this.lastMeta = meta;
    this.painted.push(now);
    this.stats.frames += 1;
    const latency = sentAt === undefined ? null : now - sentAt;
    if (latency !== null) {
      this.stats.lastLatency = latency;
      this.stats.latencies.push(latency);
      if (this.stats.latencies.length > 2000) this.stats.latencies.splice(0, 1000);
      setText(this.latencyEl, latency.toFixed(0));
    }
    this.stats.log.push({ seq: meta.seq, at: now, latency, render_ms: meta.render_ms, encode_ms: meta.encode_ms });
    if (this.stats.log.length > 2000) this.stats.log.splice(0, 1000);
    const draft = meta.draft ? " · draft" : "";
    setText(this.serverEl, `render ${fmtMs(meta.render_ms)} · png ${fmtMs(meta.encode_ms)}${draft}`);
    this.el.dataset.seq = String(meta.seq);
    const drafted = meta.draft ? "true" : "false";
    if (this.el.dataset.draft !== drafted) this.el.dataset.draft = drafted;
    this.setState("live");
    this._showFps();
    this.el.dispatchEvent(new CustomEvent("painted", { detail: { seq: meta.seq, at: now, latency, meta } }));
  }

  setState(state) {
    if (this.el.dataset.state !== state) this.el.dataset.state = state; // a style rule reads it
  }

  showStatus(text, { kind = "error", onClick = null } = {}) {
    this.statusEl.hidden = false;
    this.statusEl.textContent = text;
    this.statusEl.className = `preview-status ${kind}`;
    this.statusEl.title = onClick ? "Click to show it in the editor" : "";
    this.statusClick = onClick;
  }

  hideStatus() {
    this.statusEl.hidden = true;
    this.statusClick = null;
  }

  _showFps() {
    const cutoff = performance.now() - FPS_WINDOW_MS;
    while (this.painted.length && this.painted[0] < cutoff) this.painted.shift();
    setText(this.fpsEl, String(this.painted.length));
  }
}

const fmtMs = (v) => (typeof v === "number" ? `${v.toFixed(1)} ms` : "–");
