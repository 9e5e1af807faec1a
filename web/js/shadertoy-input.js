// Shadertoy's inputs for every pass (shaders/README.md): u_mouse and u_frame go up with each state
// (the stream's `mouse` and `frame`), beside u_time and u_resolution, which the server sets.
// u_mouse is iMouse: xy the pointer while a button is held over the preview, zw where it was
// pressed, positive while held and negated after release; pixels of the image, origin at its
// bottom-left like gl_FragCoord. u_frame is iFrame: the frames painted since the page loaded.

const MOUSE = /\bu_mouse\b/;

export class ShadertoyInput {
  constructor({ preview, doc, onChange }) {
    this.preview = preview;
    this.doc = doc;
    this.onChange = onChange; // a state worth sending (only when some shader reads u_mouse)
    this.mouse = [0, 0, 0, 0];
    this.down = false;
    const area = preview.el;
    area.addEventListener("pointerdown", (e) => {
      if (e.button !== 0) return;
      const [x, y] = this._pixel(e);
      this.down = true;
      this.mouse = [x, y, x, y];
      this._changed();
    });
    area.addEventListener("pointermove", (e) => {
      if (!this.down) return;
      const [x, y] = this._pixel(e);
      this.mouse = [x, y, this.mouse[2], this.mouse[3]];
      this._changed();
    });
    const up = () => {
      if (!this.down) return;
      this.down = false;
      this.mouse = [this.mouse[0], this.mouse[1], -Math.abs(this.mouse[2]), -Math.abs(this.mouse[3])];
      this._changed();
    };
    window.addEventListener("pointerup", up, true);
    window.addEventListener("pointercancel", up, true);
  }

  /** What goes into every stream state. */
  state() {
    return { mouse: this.mouse.map((v) => Math.round(v * 100) / 100), frame: this.preview.stats.frames };
  }

  /** Does a shader of the preset (its overrides) read u_mouse? Only then does moving it render. */
  usesMouse() {
    return Object.values(this.doc.preset?.shaders || {}).some((text) => MOUSE.test(text));
  }

  _changed() {
    if (this.usesMouse()) this.onChange?.();
  }

  _pixel(e) {
    const frame = this.preview.canvas;
    const box = frame.getBoundingClientRect();
    const x = ((e.clientX - box.left) * frame.width) / box.width;
    const y = frame.height - ((e.clientY - box.top) * frame.height) / box.height;
    return [Math.min(frame.width, Math.max(0, x)), Math.min(frame.height, Math.max(0, y))];
  }
}
