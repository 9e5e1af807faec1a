// Regress's verdict on the frame on screen, in a module worker (verdict-worker.js) so that a
// frame's comparison (tens to hundreds of ms: bench/README.md) never holds the page up. One job
// runs at a time; a job asked for meanwhile replaces any still waiting (only the latest frame
// matters; the replaced one answers null). Where the worker cannot start, the main thread does it.

import { compareImages } from "./image-rule.js";

export class Verdicts {
  constructor() {
    this.worker = null;
    this.broken = false; // the worker failed: judge here
    this.running = null;
    this.waiting = null;
  }

  /** image-rule.js's compareImages(actual, reference, tolerance), answered later (the images
   * are copied to the worker: a frame's few MB). Null when a newer job replaced this one. */
  judge(actual, reference, tolerance) {
    return new Promise((resolve) => {
      this.waiting?.resolve(null);
      this.waiting = { actual, reference, tolerance, resolve };
      if (!this.running) this._next();
    });
  }

  _next() {
    const job = this.waiting;
    this.waiting = null;
    this.running = job;
    if (!job) return;
    const worker = this.broken ? null : this._worker();
    if (!worker) {
      this.running = null;
      job.resolve(compareImages(job.actual, job.reference, job.tolerance));
      this._next();
      return;
    }
    const plain = (img) => ({ width: img.width, height: img.height, data: img.data });
    const message = { actual: plain(job.actual), reference: plain(job.reference), tolerance: job.tolerance };
    worker.postMessage(message);
  }

  _worker() {
    if (this.worker) return this.worker;
    try {
      this.worker = new Worker(new URL("./verdict-worker.js", import.meta.url), { type: "module" });
    } catch {
      this.broken = true;
      return null;
    }
    this.worker.onmessage = ({ data }) => {
      const job = this.running;
      this.running = null;
      job?.resolve(data);
      this._next();
    };
    this.worker.onerror = (event) => {
      event.preventDefault();
      this.broken = true; // from now on judged here, this job first
      this.worker.terminate();
      const job = this.running;
      this.running = null;
      if (job && this.waiting) job.resolve(null); // a newer frame waits: that one
      else if (job) this.waiting = job;
      this._next();
    };
    return this.worker;
  }
}
