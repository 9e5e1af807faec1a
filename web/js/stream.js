// The live preview's transport: one WebSocket to /api/stream that carries states up and PNG
// frames down (docs: web/README.md, protocol from server/api). The page sends the whole state on
// every change; the server keeps only the newest and renders it once the previous frame is acked,
// so the page must ack every frame it receives (after painting it) or the stream stalls.
//
// Events: "status" {state: connecting|live|closed, reason}, "hello", "frame" {meta, blob, sentAt},
// "error" {message}, "changed" {kind, path}.

const RETRY_MS = [300, 1000, 2000, 5000];

export class FrameStream extends EventTarget {
  constructor(url) {
    super();
    this.url = url;
    this.ws = null;
    this.seq = 0;
    this.lastState = null; // resent after a reconnect
    this.sentAt = new Map(); // seq -> performance.now() of the change it carries
    this.pendingMeta = null; // a frame's JSON header, waiting for its binary body
    this.retries = 0;
    this.state = "connecting";
  }

  connect() {
    this._status("connecting");
    const ws = new WebSocket(this.url);
    ws.binaryType = "blob"; // createImageBitmap takes a Blob directly
    this.ws = ws;
    ws.onopen = () => {
      this.retries = 0;
      this._status("live");
      if (this.lastState) this._sendState(this.lastState, performance.now());
    };
    ws.onmessage = (event) => this._receive(event.data);
    ws.onclose = (event) => {
      if (this.ws !== ws) return;
      this.ws = null;
      this.pendingMeta = null;
      // A refused handshake (wrong Origin or token) reaches a page only as 1006, like a server
      // that is down; after a few tries say what to check (a restarted server has a new token).
      const refused = event.code === 1008;
      const reason = refused
        ? `refused: ${event.reason || "origin or token"}`
        : this.retries >= 2 ? "no stream: is the server running? (reload after a restart)" : "";
      this._status("closed", reason);
      const delay = RETRY_MS[Math.min(this.retries++, RETRY_MS.length - 1)];
      setTimeout(() => this.connect(), refused ? 5000 : delay);
    };
  }

  /** Send the full state {preset, target, time}; `changedAt` is when the user made the change. */
  send(state, changedAt = performance.now()) {
    this.lastState = state;
    if (this.ws?.readyState === WebSocket.OPEN) this._sendState(state, changedAt);
  }

  /** Acknowledge a frame (its seq, and `frame`, which sending of that seq it was). */
  ack(seq, frame) {
    if (this.ws?.readyState === WebSocket.OPEN) this.ws.send(JSON.stringify({ type: "ack", seq, frame }));
  }

  _sendState(state, changedAt) {
    const seq = ++this.seq;
    this.sentAt.set(seq, changedAt);
    // Only the newest few can still be answered; older seqs were overtaken (latest wins).
    for (const old of this.sentAt.keys()) {
      if (old < seq - 64) this.sentAt.delete(old);
      else break;
    }
    this.ws.send(JSON.stringify({ type: "state", seq, ...state }));
  }

  _receive(data) {
    if (typeof data !== "string") {
      const meta = this.pendingMeta;
      this.pendingMeta = null;
      if (!meta) return; // a body without a header: ignore it rather than mis-pair
      // Each change's latency counts once: a re-render of the same state (the server does one
      // after a shader file changes on disk) is a frame, not an answer to anything new.
      const sentAt = this.sentAt.get(meta.seq);
      this.sentAt.delete(meta.seq);
      this._emit("frame", { meta, blob: data, sentAt, latest: meta.seq === this.seq });
      return;
    }
    let msg;
    try {
      msg = JSON.parse(data);
    } catch {
      return;
    }
    if (msg.type === "frame") this.pendingMeta = msg;
    else if (msg.type === "error") this._emit("error", { ...msg, latest: msg.seq === this.seq });
    else if (msg.type === "changed") this._emit("changed", msg);
    else if (msg.type === "hello") this._emit("hello", msg);
  }

  _status(state, reason = "") {
    this.state = state;
    this._emit("status", { state, reason });
  }

  _emit(type, detail) {
    this.dispatchEvent(new CustomEvent(type, { detail }));
  }
}

export function streamUrl(token) {
  const scheme = location.protocol === "https:" ? "wss" : "ws";
  return `${scheme}://${location.host}/api/stream?token=${encodeURIComponent(token)}`;
}
