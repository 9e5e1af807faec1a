// The pass inspector's list: every render target the open preset has, by the server's rule
// (server/pipeline.py, available_targets): the four base targets, then each edge and post
// entry's declared `targets` (GET /api/techniques), an entry that repeats a technique
// getting its names suffixed -2, -3, … in list order. Known without asking the server, so the
// menu follows an added or removed entry at once.

export const BASE_TARGETS = ["final", "color", "normal", "depth"];

/** Whether a target made only in some modes ({param: [allowed values]}, the technique's
 * `target_when`) is made with these params; a param the entry leaves out has its default. */
function made(rule, params, defaults) {
  const value = (key) => params?.[key] ?? defaults?.[key];
  return !rule || Object.entries(rule).every(([key, allowed]) => allowed.includes(value(key)));
}

/** [{name, title}] for a preset; `techniques` maps name -> {title, targets}, `info` the base
 * targets' descriptions (GET /api/techniques' `targets`). */
export function presetTargets(preset, techniques, info = {}) {
  const out = BASE_TARGETS.map((name) => ({ name, title: info[name] || "" }));
  if (!preset) return out;
  const seen = new Map();
  const add = (name, title) => out.some((t) => t.name === name) || out.push({ name, title });
  const lists = [["edges", "edge pass"], ["post", "post pass"]];
  for (const [key, noun] of lists) {
    (preset[key] || []).forEach((entry, i) => {
      const tech = techniques.get(entry?.technique);
      if (!tech) return;
      const n = (seen.get(tech.name) || 0) + 1;
      seen.set(tech.name, n);
      const suffix = n === 1 ? "" : `-${n}`;
      for (const t of tech.targets ?? []) {
        if (made(tech.target_when?.[t], entry.params, tech.defaults)) add(t + suffix, `from ${noun} ${i + 1} (${tech.title})`);
      }
    });
  }
  return out;
}
