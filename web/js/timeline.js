// Time for animated presets (any active shader that uses u_time): play/pause and a scrub. While
// playing, the page asks for the next time as soon as a frame is painted, so the animation runs
// as fast as frames come back and never queues (the stream is one frame in flight anyway).

const LOOP_S = 20; // the scrub's length; playback wraps there

export class Timeline extends EventTarget {
  constructor({ root, playButton, scrub, readout }) {
    super();
    this.root = root;
    this.playButton = playButton;
    this.scrub = scrub;
    this.readout = readout;
    this.time = 0;
    this.playing = false;
    this.animated = false;
    this.startedAt = 0; // performance.now() when play began
    this.startTime = 0; // this.time when play began
    scrub.max = String(LOOP_S);
    playButton.addEventListener("click", () => this.toggle());
    scrub.addEventListener("input", () => {
      this.seek(Number(scrub.value));
    });
  }

  setAnimated(animated) {
    this.animated = animated;
    this.root.hidden = !animated;
    if (!animated && this.playing) this.pause();
  }

  toggle() {
    if (this.playing) this.pause();
    else this.play();
  }

  play() {
    if (!this.animated) return;
    this.playing = true;
    this.startedAt = performance.now();
    this.startTime = this.time;
    this._show();
    this._emit();
  }

  pause() {
    this.tick();
    this.playing = false;
    this._show();
    this._emit();
  }

  seek(time) {
    this.time = Math.max(0, Math.min(LOOP_S, time));
    if (this.playing) {
      this.startedAt = performance.now();
      this.startTime = this.time;
    }
    this._show();
    this._emit();
  }

  /** Advance the clock (while playing); returns the current time in seconds. */
  tick() {
    if (this.playing) {
      const t = this.startTime + (performance.now() - this.startedAt) / 1000;
      this.time = t % LOOP_S;
      this._show();
    }
    return this.time;
  }

  _show() {
    this.playButton.textContent = this.playing ? "❚❚" : "▶";
    this.playButton.setAttribute("aria-label", this.playing ? "pause" : "play");
    this.scrub.value = String(this.time);
    this.readout.textContent = `${this.time.toFixed(2)} s`;
  }

  _emit() {
    this.dispatchEvent(new CustomEvent("change", { detail: { time: this.time, playing: this.playing } }));
  }
}
