// The separable Gaussian of server/image_compare.py gaussian_blur, in float32 step for step as
// numpy does it (radius 3 sigma, edges clamped; rows first, then columns, taps summed in order),
// so that the page's low-pass figures are regress's to the last bit.

/** numpy's pairwise sum of a short float64 array (8 accumulators, then the rest in order). */
function numpySum(values) {
  const n = values.length;
  if (n < 8) return values.reduce((s, v) => s + v, 0);
  const r = values.slice(0, 8);
  let i = 8;
  for (; i < n - (n % 8); i += 8) for (let j = 0; j < 8; j += 1) r[j] += values[i + j];
  let sum = (r[0] + r[1] + (r[2] + r[3])) + (r[4] + r[5] + (r[6] + r[7]));
  for (; i < n; i += 1) sum += values[i];
  return sum;
}

/** The normalised kernel, float32, as image_compare computes it. */
export function gaussianKernel(sigma) {
  const r = Math.max(1, Math.floor(3 * sigma + 0.5));
  const k = new Float64Array(2 * r + 1);
  for (let i = 0; i < k.length; i += 1) {
    const x = (i - r) / sigma;
    k[i] = Math.exp(-0.5 * (x * x));
  }
  const sum = numpySum(k);
  return Float32Array.from(k, (v) => Math.fround(v / sum));
}

/** Blur one float32 plane (width x height), edges clamped, into a new array. `box` ({x0, y0,
 * x1, y1}, end exclusive) holds every non-zero value: outside it grown by the radius the blur is
 * 0, and is left so (the same numbers, only those that can be non-zero computed). */
export function blurPlane(plane, width, height, kernel, box = { x0: 0, y0: 0, x1: width, y1: height }) {
  const r = (kernel.length - 1) / 2;
  const ya = Math.max(0, box.y0 - r);
  const yb = Math.min(height, box.y1 + r);
  const xa = Math.max(0, box.x0 - r);
  const xb = Math.min(width, box.x1 + r);
  const rows = new Float32Array(width * height);
  for (let i = 0; i < kernel.length; i += 1) {
    const k = kernel[i];
    for (let y = ya; y < yb; y += 1) {
      const src = Math.min(height - 1, Math.max(0, y + i - r)) * width;
      const dst = y * width;
      for (let x = box.x0; x < box.x1; x += 1) rows[dst + x] += Math.fround(k * plane[src + x]);
    }
  }
  const out = new Float32Array(width * height);
  const last = width - 1;
  for (let i = 0; i < kernel.length; i += 1) {
    const k = kernel[i];
    const d = i - r;
    for (let y = ya; y < yb; y += 1) {
      const row = y * width;
      for (let x = xa; x < xb; x += 1) {
        const sx = x + d;
        out[row + x] += Math.fround(k * rows[row + (sx < 0 ? 0 : sx > last ? last : sx)]);
      }
    }
  }
  return out;
}
