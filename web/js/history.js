// Undo and redo of the open preset: every edit of the document (a control, the camera, the light,
// an edge or post list) becomes a step of path-level changes {path, before, after}, so that an
// undo restores document state (and the controls, the stream and the preview follow it) rather
// than whatever a focused text field remembers. One step per gesture: every change while one
// pointer press lasts (a slider drag, an orbit) is one step, so is every change made in one task
// (Reset sets camera and light together), and so are quick repeats on the same path (typing
// "0.35" into a number field, wheel zoom, a colour picker's stream of inputs).
//
// Shader text is not a step here: the GLSL editor keeps its own undo inside it, and the
// uniform defaults it writes follow the text. Loading a preset starts a new history.
//
// Events: "change" (the list or the position moved).

import { canonical, clone } from "./dom.js";
import { labelOf } from "./field-labels.js";

const MERGE_MS = 800; // quick repeats on the same path within this are one step
const MAX_STEPS = 300;
// Origins whose changes are not steps: the editor (own undo), the uniform defaults derived from
// the text, and this module's own undo and redo.
const UNRECORDED = new Set(["editor", "uniforms", "history"]);

export class EditHistory extends EventTarget {
  constructor({ doc }) {
    super();
    this.doc = doc;
    this.steps = []; // [{label, changes: [{path, before, after}], structural, origin, ...}]
    this.index = 0; // how many steps are applied: undo goes to index - 1
    this.shadow = null; // the document as of the last change seen: where `before` comes from
    this.openedAs = "";
    this.gesture = null; // id of the pointer press in progress
    this._gestures = 0;
    this._task = 0;
    this._taskQueued = false;
    this.applying = false;
    doc.addEventListener("load", () => this.reset());
    doc.addEventListener("change", (e) => this._record(e.detail));
    // Capture phase: sliders are native and the preview captures the pointer.
    document.addEventListener("pointerdown", () => (this.gesture = ++this._gestures), true);
    const end = () => (this.gesture = null);
    window.addEventListener("pointerup", end, true);
    window.addEventListener("pointercancel", end, true);
    window.addEventListener("blur", end);
  }

  get canUndo() {
    return this.index > 0;
  }

  get canRedo() {
    return this.index < this.steps.length;
  }

  /** A new history for the document as it is now (a preset opened or reloaded). */
  reset() {
    this.steps = [];
    this.index = 0;
    this.shadow = clone(this.doc.preset);
    this.openedAs = this.doc.name;
    this._emit();
  }

  undo() {
    if (!this.canUndo) return false;
    const step = this.steps[--this.index];
    this._apply(step, [...step.changes].reverse(), "before");
    return true;
  }

  redo() {
    if (!this.canRedo) return false;
    const step = this.steps[this.index++];
    this._apply(step, step.changes, "after");
    return true;
  }

  /** Go to the state after `count` steps (0: as opened). */
  jump(count) {
    const to = Math.max(0, Math.min(this.steps.length, count));
    while (this.index > to) this.undo();
    while (this.index < to) this.redo();
  }

  _apply(step, changes, side) {
    this.applying = true;
    try {
      for (const change of changes) {
        this.doc.set(change.path, clone(change[side]), { structural: step.structural, origin: "history" });
      }
    } finally {
      this.applying = false;
    }
    this._emit();
  }

  _record({ path, structural, origin }) {
    if (!this.shadow) this.shadow = {};
    let where = path;
    let after = this.doc.get(where);
    // Deleting an array item splices: the list itself is what changed.
    if (after === undefined && Array.isArray(getIn(this.shadow, where.slice(0, -1)))) {
      where = where.slice(0, -1);
      after = this.doc.get(where);
    }
    const before = getIn(this.shadow, where);
    after = clone(after);
    this.shadow = setIn(this.shadow, where, clone(after));
    if (this.applying || UNRECORDED.has(origin)) return;
    if (canonical(before) === canonical(after)) return;
    const task = this._currentTask();
    const now = performance.now();
    const top = this.index === this.steps.length ? this.steps.at(-1) : null;
    const last = top?.changes.at(-1);
    const merge =
      top &&
      (top.task === task ||
        (this.gesture !== null && top.gesture === this.gesture) ||
        (this.gesture === null && top.gesture === null && top.presses === this._gestures &&
          !structural && !top.structural && top.origin === origin && top.changes.length === 1 &&
          samePath(last.path, where) && now - top.at < MERGE_MS));
    if (merge) {
      if (last && samePath(last.path, where)) last.after = after;
      else top.changes.push({ path: where, before, after });
      top.structural ||= structural;
      top.at = now;
      // A drag that came back to where it started changed nothing.
      top.changes = top.changes.filter((c) => canonical(c.before) !== canonical(c.after));
      if (!top.changes.length) {
        this.steps.pop();
        this.index = this.steps.length;
      } else {
        top.label = describe(top);
      }
    } else {
      this.steps.length = this.index; // a new edit drops the redo branch
      const step = {
        changes: [{ path: where, before, after }],
        structural,
        origin,
        gesture: this.gesture,
        presses: this._gestures, // a click anywhere since ends a run of quick repeats
        task,
        at: now,
      };
      step.label = describe(step);
      this.steps.push(step);
      if (this.steps.length > MAX_STEPS) this.steps.shift();
      this.index = this.steps.length;
    }
    this._emit();
  }

  /** A number that stays the same for the changes made in one task (one event handler). */
  _currentTask() {
    if (!this._taskQueued) {
      this._taskQueued = true;
      queueMicrotask(() => {
        this._taskQueued = false;
        this._task++;
      });
    }
    return this._task;
  }

  _emit() {
    this.dispatchEvent(new CustomEvent("change"));
  }
}

// -- labels: what a step changed, in the words of the panel ------------------------------------

/** "threshold 0.5 → 0.62", "camera", "edges: moved sobel to 1", "material: cel → hatching". */
export function describe(step) {
  if (step.origin === "restore") return "restored unsaved edits";
  const parts = step.changes.map((c) => describeChange(c, step.origin));
  const unique = [...new Set(parts)];
  return unique.length > 2 ? `${unique.slice(0, 2).join("; ")}; +${unique.length - 2} more` : unique.join("; ");
}

function describeChange({ path, before, after }, origin) {
  const where = pathLabel(path);
  const key = path.join(".");
  if (key === "scene.camera") return origin === "camera" ? "camera view" : "camera";
  if (/^scene\.lights(\.0(\.direction)?)?$/.test(key) && origin === "camera") return "key light direction";
  if ((key === "edges" || key === "post") && (Array.isArray(before) || Array.isArray(after))) {
    return `${key}: ${listChange(before || [], after || [])}`;
  }
  if (isTechnique(before) && isTechnique(after) && before.technique !== after.technique) {
    return `${where || "material"}: ${before.technique} → ${after.technique}`;
  }
  if (isScalar(before) && isScalar(after)) return `${where} ${show(before)} → ${show(after)}`;
  if (after === undefined || after === null) return `${where}: none`;
  return `${where} changed`;
}

function listChange(before, after) {
  const names = (list) => list.map((e) => e?.technique ?? "?");
  const a = names(before);
  const b = names(after);
  if (b.length > a.length) return `added ${b.find((n, i) => n !== a[i]) ?? b.at(-1)}`;
  if (b.length < a.length) return `removed ${a.find((n, i) => n !== b[i]) ?? a.at(-1)}`;
  if (a.join() !== b.join()) {
    const i = a.findIndex((n, k) => n !== b[k]);
    return `moved ${a[i]} ${b.indexOf(a[i]) > i ? "down" : "up"}`;
  }
  return "entries changed";
}

/** material.params.threshold → "threshold"; edges.1.params.k → "edge 2 k". */
function pathLabel(path) {
  const out = [];
  for (let i = 0; i < path.length; i++) {
    const key = path[i];
    if (key === "params" || (key === "material" && i === 0)) continue;
    if ((key === "edges" || key === "post") && typeof path[i + 1] === "number") {
      out.push(`${key === "edges" ? "edge" : "post"} ${path[i + 1] + 1}`);
      i++;
    } else if (typeof key === "number") {
      out.push(String(key + 1));
    } else {
      out.push(labelOf(key));
    }
  }
  return out.join(" ");
}

const isScalar = (v) => v === undefined || v === null || ["number", "string", "boolean"].includes(typeof v);
const isTechnique = (v) => v && typeof v === "object" && typeof v.technique === "string";

function show(v) {
  if (v === undefined) return "default";
  if (typeof v === "number") return String(Number(v.toFixed(4)));
  return String(v);
}

function samePath(a, b) {
  return a.length === b.length && a.every((k, i) => k === b[i]);
}

function getIn(node, path) {
  for (const key of path) {
    if (node === null || node === undefined) return undefined;
    node = node[key];
  }
  return clone(node);
}

/** `node` with `value` at `path` (created along the way; undefined deletes, as doc.set does). */
function setIn(node, path, value) {
  if (!path.length) return value;
  const root = node && typeof node === "object" ? node : {};
  let cur = root;
  for (let i = 0; i < path.length - 1; i++) {
    const key = path[i];
    if (cur[key] === null || typeof cur[key] !== "object") cur[key] = typeof path[i + 1] === "number" ? [] : {};
    cur = cur[key];
  }
  const last = path.at(-1);
  if (value === undefined) {
    if (Array.isArray(cur)) cur.splice(last, 1);
    else delete cur[last];
  } else {
    cur[last] = value;
  }
  return root;
}
