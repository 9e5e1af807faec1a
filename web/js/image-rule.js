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
 * clamped), of an RGBA image: two Uint8Arrays of 3 values a pixel. */
function neighbourhoodRange(data, width, height) {
  const lo = new Uint8Array(width * height * 3);
  const hi = new Uint8Array(width * height * 3);
  for (let y = 0; y < height; y += 1) {
    const y0 = Math.max(0, y - 1);
    const y1 = Math.min(height - 1, y + 1);
    for (let x = 0; x < width; x += 1) {
      const x0 = Math.max(0, x - 1);
      const x1 = Math.min(width - 1, x + 1);
      const o = (y * width + x) * 3;
      for (let c = 0; c < 3; c += 1) {
        let l = 255;
        let h = 0;
        for (let yy = y0; yy <= y1; yy += 1) {
          for (let xx = x0; xx <= x1; xx += 1) {
            const v = data[(yy * width + xx) * 4 + c];
            if (v < l) l = v;
            if (v > h) h = v;
          }
        }
        lo[o + c] = l;
        hi[o + c] = h;
      }
    }
  }
  return { lo, hi };
}

/** How far each pixel of `data` lies outside [lo, hi] on its worst channel, into `out` (max). */
function outside(data, { lo, hi }, out) {
  for (let p = 0; p < out.length; p += 1) {
    let worst = out[p];
    for (let c = 0; c < 3; c += 1) {
      const v = data[p * 4 + c];
      const d = Math.max(lo[p * 3 + c] - v, v - hi[p * 3 + c]);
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
  const nonzero = [false, false, false];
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
      planes[c][p] = d;
      if (d) nonzero[c] = true;
      if (Math.abs(d) > worst) worst = Math.abs(d);
    }
    if (worst > t.channel) plainCount += 1;
    if (worst > maxChannelDiff) maxChannelDiff = worst;
  }
  const fraction = total ? differing / total : 0;
  const run = fraction > t.max_fraction ? null : largestCluster(differs, width, height);
  // The low-pass of the signed difference, its largest channel; a channel equal everywhere
  // blurs to zero.
  const kernel = gaussianKernel(t.sigma);
  const lowpass = new Float32Array(total);
  for (let c = 0; c < 3; c += 1) {
    if (!nonzero[c]) continue;
    const blurred = blurPlane(planes[c], width, height, kernel);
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
