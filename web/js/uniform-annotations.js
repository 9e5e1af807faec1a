// User uniforms: a uniform declared in edited GLSL that no technique sets gets a control from a
// comment on its declaration line (syntax in web/README.md), e.g.
//   uniform float u_wobble;          // @range 0 1 0.5   wobble amount
//   uniform vec3  u_tint;            // @color #ff8800
// The declaration becomes a small JSON Schema, so the same SchemaForm draws its control, and
// the value goes in preset.uniforms[name].

const DECL =
  /^\s*uniform\s+(?:(?:lowp|mediump|highp)\s+)?(float|int|uint|bool|[biu]?vec[234])\s+([A-Za-z_]\w*)\s*(?:=\s*([^;]+))?;\s*(?:\/\/(.*))?$/;

/** Every single-variable uniform declaration of simple type in one file's source. */
export function parseUniforms(source, file = "") {
  const out = [];
  const lines = source.split("\n");
  let inBlock = false;
  lines.forEach((raw, i) => {
    let line = raw;
    if (inBlock) {
      const end = line.indexOf("*/");
      if (end < 0) return;
      line = line.slice(end + 2);
      inBlock = false;
    }
    const start = line.indexOf("/*");
    if (start >= 0 && line.indexOf("*/", start) < 0 && !line.slice(0, start).includes("//")) {
      inBlock = true;
      line = line.slice(0, start);
    }
    const m = DECL.exec(line);
    if (!m) return;
    const [, type, name, init, comment = ""] = m;
    const spec = parseAnnotation(comment);
    out.push({ name, type, init: init?.trim(), file, line: i + 1, ...spec });
  });
  return out;
}

/** "@range 0 1 0.5 @step 0.1 free text" -> {annotated, range, step, values, color, toggle, note} */
export function parseAnnotation(comment) {
  const spec = { annotated: false, note: "" };
  if (!comment.includes("@")) return spec;
  const notes = [];
  for (const chunk of comment.split(/(?=@[a-z]+)/)) {
    const m = /^@([a-z]+)\s*(.*)$/s.exec(chunk.trim());
    if (!m) {
      notes.push(chunk.trim());
      continue;
    }
    const [, tag, rest] = m;
    const words = rest.trim().split(/\s+/).filter(Boolean);
    const numbers = [];
    while (words.length && isNumber(words[0])) numbers.push(Number(words.shift()));
    if (tag === "range" && numbers.length >= 2) {
      spec.range = [numbers[0], numbers[1]];
      if (numbers.length >= 3) spec.values = numbers.slice(2);
    } else if (tag === "step" && numbers.length) {
      spec.step = numbers[0];
    } else if ((tag === "value" || tag === "default" || tag === "vec") && numbers.length) {
      spec.values = numbers;
    } else if (tag === "color") {
      spec.color = /^#[0-9a-fA-F]{6}$/.test(words[0] || "") ? words.shift().toLowerCase() : "#ffffff";
    } else if (tag === "toggle") {
      spec.toggle = true;
      if (/^(true|on|1)$/i.test(words[0] || "")) (spec.values = [true]), words.shift();
      else if (/^(false|off|0)$/i.test(words[0] || "")) (spec.values = [false]), words.shift();
    } else {
      notes.push(chunk.trim());
      continue;
    }
    spec.annotated = true;
    if (words.length) notes.push(words.join(" "));
  }
  spec.note = notes.filter(Boolean).join(" ");
  return spec;
}

const isNumber = (w) => /^[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?$/i.test(w);

function size(type) {
  const m = /vec([234])$/.exec(type);
  return m ? Number(m[1]) : 1;
}

function initValues(init) {
  if (!init) return null;
  if (/^(true|false)$/.test(init)) return [init === "true"];
  const nums = init.match(/[-+]?(\d+\.?\d*|\.\d+)(e[-+]?\d+)?/gi);
  return nums ? nums.map(Number) : null;
}

/** The JSON Schema for a uniform's control, with its default. */
export function uniformSchema(u) {
  const n = size(u.type);
  const integer = /^(int|uint|[iu]vec)/.test(u.type);
  const given = u.values || initValues(u.init);
  const description = [u.note, `${u.type} ${u.name} (${u.file}:${u.line})`].filter(Boolean).join(" · ");
  if (u.type === "bool" || u.type.startsWith("bvec")) {
    const v = Boolean(given?.[0] ?? false);
    return { type: "boolean", default: v, description };
  }
  if (u.color && n >= 3) {
    const hex = u.color;
    const rgb = [1, 3, 5].map((i) => Number((parseInt(hex.slice(i, i + 2), 16) / 255).toFixed(4)));
    const fromInit = given && given.length >= 3 ? given.slice(0, n) : null;
    const value = fromInit || (n === 4 ? [...rgb, 1] : rgb);
    return { type: "array", format: "color", default: value, description };
  }
  const item = { type: integer ? "integer" : "number" };
  if (u.range) {
    item.minimum = Math.min(...u.range);
    item.maximum = Math.max(...u.range);
  }
  if (u.type === "uint") item.minimum = Math.max(item.minimum ?? 0, 0);
  if (u.step) item["x-step"] = u.step;
  const start = item.minimum !== undefined && item.minimum > 0 ? item.minimum : 0;
  const comp = (i) => {
    const v = given?.[Math.min(i, given.length - 1)] ?? start;
    return integer ? Math.round(v) : v;
  };
  if (n === 1) return { ...item, default: comp(0), description };
  return {
    type: "array",
    prefixItems: Array.from({ length: n }, () => ({ ...item })),
    minItems: n,
    maxItems: n,
    default: Array.from({ length: n }, (_, i) => comp(i)),
    description,
  };
}

/**
 * Which uniforms get controls: annotated ones in any of the program's current sources, and
 * unannotated ones that the person added (declared in an override, not in the file on disk,
 * so no technique can be setting them).
 * @param current {path: source as the editor has it}
 * @param disk {path: source on disk}
 */
export function userUniforms(current, disk) {
  const known = new Set();
  for (const [path, source] of Object.entries(disk)) {
    for (const u of parseUniforms(source, path)) if (!u.annotated) known.add(u.name);
  }
  const found = new Map();
  for (const [path, source] of Object.entries(current)) {
    for (const u of parseUniforms(source, path)) {
      if (found.has(u.name)) continue;
      if (u.annotated || !known.has(u.name)) found.set(u.name, u);
    }
  }
  return [...found.values()];
}
