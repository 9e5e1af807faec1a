// The 8-connected runs of a mask (server/image_compare.py largest_cluster), by union-find.

/** The pixels of the largest 8-connected run of a width x height Uint8Array mask (non-zero
 * = set): {size, pixels} where pixels is an Int32Array of its indices (empty when none). */
export function largestCluster(mask, width, height) {
  const parent = new Int32Array(mask.length).fill(-1);
  const find = (i) => {
    let root = i;
    while (parent[root] !== root) root = parent[root];
    while (parent[i] !== root) {
      const next = parent[i];
      parent[i] = root;
      i = next;
    }
    return root;
  };
  const join = (a, b) => {
    const ra = find(a);
    const rb = find(b);
    if (ra !== rb) parent[Math.max(ra, rb)] = Math.min(ra, rb);
  };
  const set = [];
  for (let y = 0; y < height; y += 1) {
    for (let x = 0; x < width; x += 1) {
      const i = y * width + x;
      if (!mask[i]) continue;
      parent[i] = i;
      set.push(i);
      // The neighbours already visited: left, and the three above.
      if (x > 0 && mask[i - 1]) join(i, i - 1);
      if (y > 0) {
        const up = i - width;
        if (x > 0 && mask[up - 1]) join(i, up - 1);
        if (mask[up]) join(i, up);
        if (x < width - 1 && mask[up + 1]) join(i, up + 1);
      }
    }
  }
  if (!set.length) return { size: 0, pixels: new Int32Array(0) };
  const sizes = new Map();
  let best = -1;
  let bestSize = 0;
  for (const i of set) {
    const root = find(i);
    const size = (sizes.get(root) ?? 0) + 1;
    sizes.set(root, size);
    if (size > bestSize) {
      bestSize = size;
      best = root;
    }
  }
  return { size: bestSize, pixels: Int32Array.from(set.filter((i) => find(i) === best)) };
}
