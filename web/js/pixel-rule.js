// The golden-image rule of `toonlab regress` (server/regress.py compare), in one function: a pixel
// differs when any of its R, G, B channels is off by more than CHANNEL_THRESHOLD of 255. The
// difference image is regress's too: differing pixels in red over the reference dimmed to a third.
// tests/browser/test_inspect.py checks this against regress.compare on the same two PNGs.

export const CHANNEL_THRESHOLD = 8; // server/regress.py CHANNEL_THRESHOLD
export const MAX_DIFF_FRACTION = 0.005; // a preset fails past this fraction of differing pixels

/**
 * Compare two RGBA images (ImageData-like: {width, height, data}); alpha is ignored, as regress
 * compares RGB. Returns {differing, total, fraction, maxChannelDiff, passed, diff, width, height}
 * where diff is an RGBA Uint8ClampedArray of width x height. Different sizes: every pixel of
 * `actual` differs and the diff is white at its size (regress's answer).
 */
export function comparePixels(actual, reference, threshold = CHANNEL_THRESHOLD) {
  if (actual.width !== reference.width || actual.height !== reference.height) {
    const { width, height } = actual;
    const total = width * height;
    const diff = new Uint8ClampedArray(total * 4).fill(255);
    return { differing: total, total, fraction: 1, maxChannelDiff: 255, passed: false, diff, width, height };
  }
  const { width, height } = reference;
  const total = width * height;
  const diff = new Uint8ClampedArray(total * 4);
  const a = actual.data;
  const b = reference.data;
  let differing = 0;
  let maxChannelDiff = 0;
  for (let i = 0; i < total * 4; i += 4) {
    const worst = Math.max(Math.abs(a[i] - b[i]), Math.abs(a[i + 1] - b[i + 1]), Math.abs(a[i + 2] - b[i + 2]));
    if (worst > maxChannelDiff) maxChannelDiff = worst;
    if (worst > threshold) {
      differing += 1;
      diff[i] = 255;
      diff[i + 1] = 0;
      diff[i + 2] = 0;
    } else {
      diff[i] = Math.floor(b[i] / 3);
      diff[i + 1] = Math.floor(b[i + 1] / 3);
      diff[i + 2] = Math.floor(b[i + 2] / 3);
    }
    diff[i + 3] = 255;
  }
  const fraction = total ? differing / total : 0;
  return { differing, total, fraction, maxChannelDiff, passed: fraction <= MAX_DIFF_FRACTION, diff, width, height };
}

/** A PNG (Blob) decoded to ImageData exactly as stored: no colour conversion, no premultiply. */
export async function decodePng(blob) {
  const bitmap = await createImageBitmap(blob, { colorSpaceConversion: "none", premultiplyAlpha: "none" });
  try {
    const canvas = new OffscreenCanvas(bitmap.width, bitmap.height);
    const ctx = canvas.getContext("2d", { willReadFrequently: true });
    ctx.drawImage(bitmap, 0, 0);
    return ctx.getImageData(0, 0, bitmap.width, bitmap.height);
  } finally {
    bitmap.close();
  }
}
