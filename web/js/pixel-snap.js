// Canvases shown at one screen pixel per image pixel (the loupe, the contact sheet viewer): a
// canvas of CSS size N / devicePixelRatio holding N pixels is copied to the screen without
// resampling only if its content box starts on a whole device pixel. Layouts put it anywhere
// (a grid's 1fr column, a wrapped bar above it), so it is moved there through its margins: a
// fractional transform would be resampled when painted.

/** Device pixels per CSS pixel now (browser zoom changes it). */
export const deviceRatio = () => window.devicePixelRatio || 1;

/** Size `canvas` to `width` x `height` CSS pixels' worth of device pixels (rounded down), its
 * CSS size to exactly those pixels; true when its pixels changed (and were cleared). */
export function sizeForDevice(canvas, width, height) {
  const dpr = deviceRatio();
  const w = Math.max(1, Math.floor(width * dpr));
  const h = Math.max(1, Math.floor(height * dpr));
  canvas.style.width = `${w / dpr}px`;
  canvas.style.height = `${h / dpr}px`;
  if (canvas.width === w && canvas.height === h) return false;
  canvas.width = w;
  canvas.height = h;
  return true;
}

/** Move `el` onto whole device pixels through margin-top and margin-left (or margin-right, for
 * an element anchored at its right). `shift` is what was applied before ([x, y] CSS px); returns
 * the new one, to pass next time. */
export function snapToDevicePixels(el, shift = [0, 0], { anchor = "left" } = {}) {
  const dpr = deviceRatio();
  const box = el.getBoundingClientRect();
  const snap = (v, before) => {
    const unshifted = (v - before) * dpr;
    return (Math.round(unshifted) - unshifted) / dpr;
  };
  const next = [snap(box.left + el.clientLeft, shift[0]), snap(box.top + el.clientTop, shift[1])];
  el.style.marginTop = `${next[1]}px`;
  if (anchor === "right") el.style.marginRight = `${-next[0]}px`;
  else el.style.marginLeft = `${next[0]}px`;
  return next;
}
