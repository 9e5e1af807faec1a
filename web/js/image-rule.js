// The golden-image rule of `toonlab regress` (server/image_compare.py compare), ported: the
// same three detectors, the same figures, the same verdict on the same two images.
// tests/browser/test_inspect.py checks it against image_compare.compare field by field.
//
// - Structure: a pixel's distance is how far its colour lies outside the per-channel range of
//   the other image's 3x3 neighbourhood (an edge a pixel away, or any blend of the colours
//   there, is 0), both ways; it differs past `channel`. Fails past `max_fraction` of the frame,
//   or when the differing pixels form one 8-connected run of more than `max_cluster`.
// - Ink and tone mass: the signed difference blurred at `sigma` px fails past `lowpass_peak`
//   anywhere, or past `lowpass_level` on more than `lowpass_area` of the frame.

import { largestCluster } from "./clusters.js";
import { blurPlane, gaussianKernel } from "./gaussian.js";
import { DEFAULT_TOLERANCE } from "./tolerance.js";

// The difference image: the reference dimmed to a third, blue where the local mean moved, red
// where a pixel differs, yellow over the largest run of differing pixels (regress's map, plus
// the run; yellow cannot occur otherwise: a dimmed pixel is at most 85).
export const COLOURS = { moved: [40, 90, 255], differs: [255, 0, 0], run: [255, 220, 0] };

/** Per channel, the lowest and highest value over each pixel's 3x3 neighbourhood (edges
 * clamped), of an RGBA image: two Uint8Arrays laid out as RGBA (alpha's too, unused); a row's 3
 * first, then the column's (the same range, a third of the reads). */
function neighbourhoodRange(data, width, height) {
  const n = width * height * 4;
  const stride = width * 4;
  const rowLo = new Uint8Array(n);
  const rowHi = new Uint8Array(n);
  for (let row = 0; row < n; row += stride) {
    const end = row + stride;
    for (let o = row; o < end; o += 1) {
      const u = data[o - 4 >= row ? o - 4 : o];
      const v = data[o];
      const w = data[o + 4 < end ? o + 4 : o];
      rowLo[o] = Math.min(u, v, w);
      rowHi[o] = Math.max(u, v, w);
    }
  }
  const lo = new Uint8Array(n);
  const hi = new Uint8Array(n);
  for (let row = 0; row < n; row += stride) {
    const up = row > 0 ? -stride : 0;
    const down = row + stride < n ? stride : 0;
    for (let o = row, end = row + stride; o < end; o += 1) {
      lo[o] = Math.min(rowLo[o + up], rowLo[o], rowLo[o + down]);
      hi[o] = Math.max(rowHi[o + up], rowHi[o], rowHi[o + down]);
    }
  }
  return { lo, hi };
}

/** How far each pixel of `data` lies outside [lo, hi] on its worst channel, into `out` (max). */
function outside(data, { lo, hi }, out) {
  for (let p = 0, o = 0; p < out.length; p += 1, o += 4) {
    let worst = out[p];
    for (let c = o; c < o + 3; c += 1) {
      const v = data[c];
      const d = lo[c] - v > v - hi[c] ? lo[c] - v : v - hi[c];
      if (d > worst) worst = d;
    }
    out[p] = worst;
  }
}

const pct = (x, digits) => `${(x * 100).toFixed(digits)} %`;

/** Why it failed, each detector in words (regress's reasons, the page's wording). */
function reasons(r, t) {
  const out = [];
  if (r.fraction > t.max_fraction) {
    out.push({
      criterion: "fraction",
      text: `${pct(r.fraction, 3)} of pixels differ beyond a pixel's shift (allowed ${pct(t.max_fraction, 2)})`,
    });
  } else if (r.largestCluster > t.max_cluster) {
    out.push({
      criterion: "cluster",
      text: `${r.largestCluster} differing pixels in one connected run (allowed ${t.max_cluster}): a line, band or area moved or changed`,
    });
  }
  if (r.lowpassPeak > t.lowpass_peak) {
    out.push({
      criterion: "lowpass_peak",
      text: `the local mean moved by ${r.lowpassPeak.toFixed(1)}/255 (allowed ${t.lowpass_peak}): ink or tone added or taken away`,
    });
  }
  if (r.lowpassFraction > t.lowpass_area) {
    out.push({
      criterion: "lowpass_area",
      text: `the local mean moved by over ${t.lowpass_level}/255 on ${pct(r.lowpassFraction, 2)} of the frame (allowed ${pct(t.lowpass_area, 1)}): a colour or an effect's strength changed`,
    });
  }
  return out;
}

/**
 * Compare two RGBA images (ImageData-like: {width, height, data}; alpha ignored, as regress
 * compares RGB) by `tolerance` (tolerance.js: regress's names). Returns {total, differing,
 * fraction, largestCluster (null: not counted, the fraction failed already), lowpassPeak,
 * lowpassFraction, pixelFraction, maxChannelDiff, failed: [{criterion, text}], passed, diff
 * (RGBA Uint8ClampedArray), width, height}. Different sizes fail outright, the diff white.
 */
export function compareImages(actual, reference, tolerance = DEFAULT_TOLERANCE) {
  const t = tolerance;
  const { width, height } = actual;
  const total = width * height;
  if (width !== reference.width || height !== reference.height) {
    const text = `the image is ${width}x${height}, its baseline ${reference.width}x${reference.height}`;
    return {
      total, differing: total, fraction: total ? 1 : 0, largestCluster: 0, lowpassPeak: 0,
      lowpassFraction: 0, pixelFraction: 1, maxChannelDiff: 255, failed: [{ criterion: "size", text }],
      passed: false, diff: new Uint8ClampedArray(total * 4).fill(255), width, height,
    };
  }
  const a = actual.data;
  const b = reference.data;
  const distance = new Int16Array(total);
  outside(a, neighbourhoodRange(b, width, height), distance);
  outside(b, neighbourhoodRange(a, width, height), distance);
  const differs = new Uint8Array(total);
  const planes = [0, 1, 2].map(() => new Float32Array(total));
  // Per channel, the box holding its non-zero differences (end exclusive; none: x1 = 0).
  const boxes = [0, 1, 2].map(() => ({ x0: width, y0: height, x1: 0, y1: 0 }));
  let differing = 0;
  let plainCount = 0;
  let maxChannelDiff = 0;
  for (let p = 0; p < total; p += 1) {
    if (distance[p] > t.channel) {
      differs[p] = 1;
      differing += 1;
    }
    let worst = 0;
    for (let c = 0; c < 3; c += 1) {
      const d = a[p * 4 + c] - b[p * 4 + c];
      if (d === 0) continue;
      planes[c][p] = d;
      const box = boxes[c];
      const x = p % width;
      const y = (p - x) / width;
      if (x < box.x0) box.x0 = x;
      if (x >= box.x1) box.x1 = x + 1;
      if (y < box.y0) box.y0 = y;
      box.y1 = y + 1;
      const m = d < 0 ? -d : d;
      if (m > worst) worst = m;
    }
    if (worst > t.channel) plainCount += 1;
    if (worst > maxChannelDiff) maxChannelDiff = worst;
  }
  const fraction = total ? differing / total : 0;
  const run = fraction > t.max_fraction ? null : largestCluster(differs, width, height);
  // The low-pass of the signed difference, its largest channel, blurred only where it can be
  // non-zero (a channel equal everywhere blurs to zero).
  const kernel = gaussianKernel(t.sigma);
  const lowpass = new Float32Array(total);
  for (let c = 0; c < 3; c += 1) {
    if (boxes[c].x1 === 0) continue;
    const blurred = blurPlane(planes[c], width, height, kernel, boxes[c]);
    for (let p = 0; p < total; p += 1) {
      const v = Math.abs(blurred[p]);
      if (v > lowpass[p]) lowpass[p] = v;
    }
  }
  const level = Math.fround(t.lowpass_level); // numpy compares the float32 map in float32
  let lowpassPeak = 0;
  let moved = 0;
  const diff = new Uint8ClampedArray(total * 4);
  for (let p = 0; p < total; p += 1) {
    const v = lowpass[p];
    if (v > lowpassPeak) lowpassPeak = v;
    const colour = differs[p] ? COLOURS.differs : v > level ? COLOURS.moved : null;
    if (v > level) moved += 1;
    for (let c = 0; c < 3; c += 1) diff[p * 4 + c] = colour ? colour[c] : Math.floor(b[p * 4 + c] / 3);
    diff[p * 4 + 3] = 255;
  }
  if (run) for (const p of run.pixels) diff.set(COLOURS.run, p * 4);
  const result = {
    total, differing, fraction, largestCluster: run ? run.size : null, lowpassPeak,
    lowpassFraction: total ? moved / total : 0, pixelFraction: total ? plainCount / total : 0,
    maxChannelDiff, diff, width, height,
  };
  result.failed = reasons(result, t);
  result.passed = result.failed.length === 0;
  return result;
}
