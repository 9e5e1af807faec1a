// Camera and light on the preview: drag orbits around the target, Shift-drag / right-drag (or the
// Pan tool) pans, the wheel zooms, Alt-drag (or the Light tool) places the key light. Everything
// edits the preset itself (scene.camera eye/target/up, fov or height; scene.lights[0].direction),
// so what you see is what Save writes and what the curl command renders.

const sub = (a, b) => a.map((x, i) => x - b[i]);
const add = (a, b) => a.map((x, i) => x + b[i]);
const scale = (a, s) => a.map((x) => x * s);
const dot = (a, b) => a.reduce((s, x, i) => s + x * b[i], 0);
const cross = (a, b) => [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]];
const length = (a) => Math.hypot(...a);
const normalize = (a) => scale(a, 1 / (length(a) || 1));
const round = (a) => a.map((x) => Number(x.toFixed(5)));

/** Rodrigues' rotation of v about a unit axis. */
function rotate(v, axis, angle) {
  const c = Math.cos(angle);
  const s = Math.sin(angle);
  const k = cross(axis, v);
  const d = dot(axis, v) * (1 - c);
  return v.map((x, i) => x * c + k[i] * s + axis[i] * d);
}

/** right, up (on screen) and back (toward the eye) of a camera, world space. */
export function cameraBasis(cam) {
  const back = normalize(sub(cam.eye, cam.target));
  const right = normalize(cross(cam.up, back));
  const up = cross(back, right);
  return { right, up, back };
}

const MIN_POLAR = 0.02; // radians kept between the view direction and up: never parallel

/** Turn the eye about the target: yaw about the camera's up vector, pitch about its right (a
 * positive pitch, a drag downwards, raises the eye, as in three.js's OrbitControls). The angle
 * from up is clamped, so the view never becomes parallel to up, however fast the drag. */
export function orbit(cam, yaw, pitch) {
  const up = normalize(cam.up);
  const offset = rotate(sub(cam.eye, cam.target), up, -yaw);
  const right = normalize(cross(up, offset));
  const polar = Math.acos(Math.max(-1, Math.min(1, dot(normalize(offset), up))));
  const wanted = Math.max(MIN_POLAR, Math.min(Math.PI - MIN_POLAR, polar - pitch));
  return { ...cam, eye: round(add(cam.target, rotate(offset, right, wanted - polar))) };
}

/** Slide eye and target together by (dx, dy) output pixels of an image `height` pixels tall. */
export function pan(cam, dx, dy, height) {
  const { right, up } = cameraBasis(cam);
  const distance = length(sub(cam.eye, cam.target));
  const perPixel =
    cam.type === "orthographic"
      ? cam.height / height
      : (2 * distance * Math.tan(((cam.fov ?? 40) * Math.PI) / 360)) / height;
  const move = add(scale(right, -dx * perPixel), scale(up, dy * perPixel));
  return { ...cam, eye: round(add(cam.eye, move)), target: round(add(cam.target, move)) };
}

/** Wheel zoom: factor > 1 moves away (perspective) or widens the view (orthographic). */
export function zoom(cam, factor) {
  if (cam.type === "orthographic") {
    return { ...cam, height: Number(Math.min(100, Math.max(0.02, cam.height * factor)).toFixed(5)) };
  }
  const offset = sub(cam.eye, cam.target);
  const d = length(offset);
  const near = cam.near ?? 0.05;
  const far = cam.far ?? 50;
  const next = Math.min(far * 0.9, Math.max(near * 4, d * factor));
  return { ...cam, eye: round(add(cam.target, scale(offset, next / d))) };
}

/** A point on the preview (x, y in -1..1 across the image, y up) to a light direction: inside
 * the circle the front hemisphere (centre: from the viewer), the ring beyond it the back one. */
export function lightFromPoint(cam, x, y) {
  const { right, up, back } = cameraBasis(cam);
  let r = Math.hypot(x, y);
  let z;
  if (r <= 1) {
    z = Math.sqrt(1 - r * r);
  } else {
    const inner = Math.max(0, 2 - Math.min(r, 2)); // 1 at the silhouette, 0 straight behind
    x = (x / r) * inner;
    y = (y / r) * inner;
    r = inner;
    z = -Math.sqrt(Math.max(0, 1 - r * r));
  }
  const d = add(add(scale(right, x), scale(up, y)), scale(back, z));
  return round(normalize(d.every((c) => Math.abs(c) < 1e-9) ? back : d));
}

/** Inverse of lightFromPoint, for drawing the light gizmo: {x, y, behind}. */
export function pointFromLight(cam, dir) {
  const { right, up, back } = cameraBasis(cam);
  const d = normalize(dir);
  const x = dot(d, right);
  const y = dot(d, up);
  if (dot(d, back) >= 0) return { x, y, behind: false };
  const r = Math.hypot(x, y) || 1e-9;
  const R = 2 - r;
  return { x: (x / r) * R, y: (y / r) * R, behind: true };
}

/** Pointer and wheel handling on the preview element; edits the document. */
export class CameraController {
  constructor({ element, canvas, doc, gizmo, onTool }) {
    this.el = element;
    this.canvas = canvas;
    this.doc = doc;
    this.gizmo = gizmo;
    this.onTool = onTool || (() => {});
    this.tool = "orbit";
    this.drag = null;
    element.addEventListener("pointerdown", (e) => this._down(e));
    element.addEventListener("pointermove", (e) => this._move(e));
    element.addEventListener("pointerup", (e) => this._up(e));
    element.addEventListener("pointercancel", (e) => this._up(e));
    element.addEventListener("contextmenu", (e) => e.preventDefault());
    element.addEventListener("wheel", (e) => this._wheel(e), { passive: false });
    new ResizeObserver(() => this.drawGizmo()).observe(element);
  }

  get camera() {
    return this.doc.get(["scene", "camera"]);
  }

  setTool(tool) {
    this.tool = tool;
    this.el.dataset.tool = tool;
    this.drawGizmo();
    this.onTool(tool);
  }

  /** Camera and key light back to the saved preset's. */
  reset() {
    const saved = this.doc.savedPreset?.scene;
    if (!saved) return;
    this.doc.set(["scene", "camera"], structuredClone(saved.camera), { origin: "camera" });
    const light = saved.lights?.[0]?.direction;
    if (light && this.doc.get(["scene", "lights", 0])) {
      this.doc.set(["scene", "lights", 0, "direction"], [...light], { origin: "camera" });
    }
    this.drawGizmo();
  }

  _mode(e) {
    if (this.tool === "light" || e.altKey) return "light";
    if (this.tool === "pan" || e.shiftKey || e.button === 1 || e.button === 2) return "pan";
    return "orbit";
  }

  _down(e) {
    if (!this.camera || e.target.closest(".preview-status")) return;
    this.el.focus({ preventScroll: true });
    this.drag = { mode: this._mode(e), x: e.clientX, y: e.clientY, id: e.pointerId };
    this.el.setPointerCapture(e.pointerId);
    this.el.classList.add("dragging");
    if (this.drag.mode === "light") this._placeLight(e);
    e.preventDefault();
  }

  _move(e) {
    const drag = this.drag;
    if (!drag || e.pointerId !== drag.id) return;
    const dx = e.clientX - drag.x;
    const dy = e.clientY - drag.y;
    drag.x = e.clientX;
    drag.y = e.clientY;
    if (!dx && !dy) return;
    const rect = this.canvas.getBoundingClientRect();
    const cam = this.camera;
    if (drag.mode === "light") return this._placeLight(e);
    const next =
      drag.mode === "pan"
        ? pan(cam, dx * (this.canvas.height / rect.height), dy * (this.canvas.height / rect.height), this.canvas.height)
        : orbit(cam, (dx / rect.width) * Math.PI, (dy / rect.height) * Math.PI);
    this.doc.set(["scene", "camera"], next, { origin: "camera" });
    this.drawGizmo();
  }

  _up(e) {
    if (!this.drag || e.pointerId !== this.drag.id) return;
    this.drag = null;
    this.el.classList.remove("dragging");
    this.drawGizmo();
  }

  _wheel(e) {
    if (!this.camera) return;
    e.preventDefault();
    const lines = e.deltaMode === 1 ? 33 : e.deltaMode === 2 ? 400 : 1;
    const factor = Math.exp(Math.max(-200, Math.min(200, e.deltaY * lines)) * 0.0015);
    this.doc.set(["scene", "camera"], zoom(this.camera, factor), { origin: "camera" });
  }

  _placeLight(e) {
    const rect = this.canvas.getBoundingClientRect();
    const x = ((e.clientX - rect.left) / rect.width) * 2 - 1;
    const y = 1 - ((e.clientY - rect.top) / rect.height) * 2;
    const dir = lightFromPoint(this.camera, x, y);
    if (this.doc.get(["scene", "lights", 0])) {
      this.doc.set(["scene", "lights", 0, "direction"], dir, { origin: "camera" });
    } else {
      this.doc.set(["scene", "lights"], [{ direction: dir, color: "#ffffff" }], { origin: "camera", structural: true });
    }
    this.drawGizmo();
  }

  /** The light gizmo over the image: shown with the Light tool or while placing the light. */
  drawGizmo() {
    const show = this.tool === "light" || this.drag?.mode === "light";
    const dir = this.doc.get(["scene", "lights", 0, "direction"]);
    const cam = this.camera;
    // An <svg> has no .hidden property: toggle the attribute itself.
    this.gizmo.toggleAttribute("hidden", !(show && dir && cam));
    if (this.gizmo.hasAttribute("hidden")) return;
    const box = this.canvas.getBoundingClientRect();
    const host = this.el.getBoundingClientRect();
    Object.assign(this.gizmo.style, {
      left: `${box.left - host.left}px`,
      top: `${box.top - host.top}px`,
      width: `${box.width}px`,
      height: `${box.height}px`,
    });
    const p = pointFromLight(cam, dir);
    const dot_ = this.gizmo.querySelector("#light-dot");
    const ray = this.gizmo.querySelector("#light-ray");
    dot_.setAttribute("cx", String(p.x));
    dot_.setAttribute("cy", String(-p.y));
    ray.setAttribute("x2", String(p.x));
    ray.setAttribute("y2", String(-p.y));
    this.gizmo.classList.toggle("behind", p.behind);
  }
}
