// The tolerance the regression judges a preset by: regress's defaults (server/image_compare.py
// Tolerance, pinned by tests/browser/test_inspect.py), or the preset's own where it has one
// (tests/golden/NAME.tolerance.json, with its reason: GET /api/presets/{name}/golden-tolerance).

export const DEFAULT_TOLERANCE = Object.freeze({
  channel: 8, // a pixel differs when its shift-tolerant distance passes this (of 255)
  max_fraction: 0.005, // of the frame's pixels that may differ
  max_cluster: 96, // pixels in one 8-connected run
  sigma: 3.0, // px, the low-pass of the signed difference
  lowpass_peak: 30.0, // levels of 255, anywhere
  lowpass_level: 4.0, // levels of 255 ...
  lowpass_area: 0.04, // ... over at most this fraction of the frame
});
const WHOLE = new Set(["channel", "max_cluster"]);

/** The defaults with a preset's overrides (Tolerance.with_overrides); an unknown name, a value
 * that is not a finite number >= 0, or a count (channel, max_cluster) that is not whole throws,
 * naming it. */
export function withOverrides(overrides) {
  const out = { ...DEFAULT_TOLERANCE };
  for (const [key, value] of Object.entries(overrides ?? {})) {
    if (!(key in DEFAULT_TOLERANCE)) throw new Error(`unknown tolerance ${JSON.stringify(key)}`);
    if (typeof value !== "number" || !Number.isFinite(value) || value < 0) {
      throw new Error(`tolerance ${key} must be a finite number >= 0, not ${JSON.stringify(value)}`);
    }
    if (WHOLE.has(key) && !Number.isInteger(value)) {
      throw new Error(`tolerance ${key} must be a whole number, not ${value}`);
    }
    out[key] = value;
  }
  return Object.freeze(out);
}

/** The preset's tolerance: {tolerance, reason ("" for the defaults), problem (why its own could
 * not be used, or "")}. Never throws: anything wrong leaves the defaults, and says so. */
export async function presetTolerance(name) {
  const fallback = (problem) => ({ tolerance: DEFAULT_TOLERANCE, reason: "", problem });
  try {
    const reply = await fetch(`/api/presets/${encodeURIComponent(name)}/golden-tolerance`);
    if (!reply.ok) return fallback(`its tolerance could not be read (HTTP ${reply.status})`);
    const doc = await reply.json();
    if (doc.problem) return fallback(doc.problem);
    if (!doc.own) return fallback("");
    return { tolerance: withOverrides(doc.overrides), reason: String(doc.reason), problem: "" };
  } catch (err) {
    return fallback(`its tolerance is unusable: ${err.message}`);
  }
}

/** What a tolerance changes from the defaults, e.g. "max_cluster 10". */
export function describeOverrides(tolerance) {
  return Object.keys(DEFAULT_TOLERANCE)
    .filter((k) => tolerance[k] !== DEFAULT_TOLERANCE[k])
    .map((k) => `${k} ${tolerance[k]}`)
    .join(", ");
}
