// The live loop: every change to the document (or the target, or the time) sends the whole state
// over the stream; every frame is painted and then acked; every error keeps the last good image
// up, marked stale, and points at its cause (the editor line, the control, or a message).

import { describeError } from "./api.js";

const BUSY_RETRY_MS = [250, 500, 1000, 2000, 4000];

export class LiveSession {
  constructor({ doc, stream, preview, editor, controls, timeline, getTarget, onFirstFrame, draft }) {
    this.doc = doc;
    this.stream = stream;
    this.preview = preview;
    this.editor = editor;
    this.controls = controls;
    this.timeline = timeline;
    this.getTarget = getTarget;
    this.onFirstFrame = onFirstFrame || (() => {});
    this.draft = draft || { take: () => false }; // drafts.js: draft frames while dragging
    this.pendingSince = null; // earliest change not yet sent
    this.errorSeq = -1;
    this.hasFrame = false;
    this.framesSeen = 0;
    this.busyRetries = 0;
    this.retryTimer = 0;
    this.paintedSeq = -1;
    this.painting = Promise.resolve(); // paints run one after another, in arrival order
    this.staleFrames = 0; // frames that came after a newer one (a server bug if ever > 0)
    this.extraState = () => ({}); // more state fields (inspect.js: Shadertoy's mouse, frame)

    stream.addEventListener("frame", (e) => this._frame(e.detail));
    stream.addEventListener("error", (e) => this._error(e.detail));
    timeline.addEventListener("change", () => this.changed());
  }

  /** Something in the state changed: send it once this task is done (one send per event). */
  changed(at = performance.now(), { retry = false } = {}) {
    if (!this.doc.preset) return;
    if (!retry) {
      // A new change is a new try: a pending busy retry is superseded by it.
      clearTimeout(this.retryTimer);
      this.busyRetries = 0;
    }
    if (this.pendingSince !== null) return;
    this.pendingSince = at;
    queueMicrotask(() => {
      const since = this.pendingSince;
      this.pendingSince = null;
      this.stream.send(
        {
          preset: this.doc.preset,
          target: this.getTarget(),
          time: this.timeline.tick(),
          draft: this.draft.take(),
          ...this.extraState(),
        },
        since,
      );
    });
  }

  _frame(detail) {
    // Decoding takes a while; were two frames ever decoding at once, the older must not be
    // drawn last.
    this.painting = this.painting
      .then(() => this._paint(detail))
      .catch((err) => console.error("toonlab: handling a frame failed", err)); // the chain goes on
  }

  async _paint({ meta, blob, sentAt }) {
    // Sequence numbers only grow (across reconnects too): a frame older than the one on screen
    // answers a state the user has moved past, and painting it would step the image back.
    if (meta.seq < this.paintedSeq) {
      this.staleFrames += 1;
      console.warn(`toonlab: frame ${meta.seq} arrived after frame ${this.paintedSeq}; not shown`);
      this.stream.ack(meta.seq, meta.frame);
      return;
    }
    this.paintedSeq = meta.seq;
    try {
      await this.preview.paint(blob, meta, sentAt);
    } catch (err) {
      console.warn("toonlab: could not paint a frame", err);
    } finally {
      this.stream.ack(meta.seq, meta.frame); // always: an unacked frame stalls the stream
    }
    // Backstop: a draft answering the newest state while nothing is being dragged (the release
    // went unseen, or the full frame failed and this is what is left) asks for the full frame.
    if (meta.draft && !this.draft.dragging && meta.seq === this.stream.seq) this.changed();
    this.hasFrame = true;
    this.busyRetries = 0;
    if (this.framesSeen++ === 0) this.onFirstFrame();
    if (meta.seq > this.errorSeq) this._clearErrors();
    // Animation: ask for the next time as soon as this frame is up.
    if (this.timeline.playing) this.changed();
  }

  _clearErrors() {
    if (this.errorSeq === -2) return;
    this.errorSeq = -2;
    this.editor.setErrors([]);
    this.controls.showErrors([]);
    this.preview.hideStatus();
  }

  _error({ seq, status, detail, latest }) {
    this.errorSeq = seq;
    this.preview.setState(this.hasFrame ? "stale" : "waiting");
    const stale = this.hasFrame ? "Showing the last good frame.\n" : "";
    // 503: the renderer is busy or (re)starting, a passing state: ask again, a little later
    // each time, rather than leave the preview stale until the next edit.
    if (status === 503 && latest && this.busyRetries < BUSY_RETRY_MS.length) {
      const delay = BUSY_RETRY_MS[this.busyRetries++];
      this.preview.showStatus(`${stale}${describeError(status, detail)}\nTrying again in ${delay} ms…`, { kind: "info" });
      this.retryTimer = setTimeout(() => this.changed(performance.now(), { retry: true }), delay);
      return;
    }
    if (detail && typeof detail === "object" && !Array.isArray(detail) && Array.isArray(detail.errors)
        && detail.errors.some((e) => e.file)) {
      const errors = detail.errors.filter((e) => e.file);
      this.editor.setErrors(errors);
      this.controls.showErrors([]);
      const first = errors[0];
      const lines = errors.slice(0, 4).map((e) => `${e.file}:${e.line ?? "?"}: ${e.message}`);
      if (errors.length > 4) lines.push(`… ${errors.length - 4} more`);
      this.preview.showStatus(`${stale}${detail.message || "shader error"}\n${lines.join("\n")}`, {
        onClick: () => this.editor.jump(first.file, first.line),
      });
      return;
    }
    this.editor.setErrors([]);
    if (Array.isArray(detail)) {
      this.controls.showErrors(detail);
      this.preview.showStatus(`${stale}The preset is invalid:\n${describeError(status, detail)}`);
      return;
    }
    this.controls.showErrors([]);
    const what = status === 504 ? "The render ran past its deadline (the worker was replaced)." : "";
    this.preview.showStatus(`${stale}${[what, describeError(status, detail)].filter(Boolean).join("\n")}`);
  }
}
