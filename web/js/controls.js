// The parameter panel: sections of controls generated from the preset's JSON Schema
// (GET /api/schema, every technique's params_schema inside it) plus the user uniforms found in
// the GLSL. Only the mesh picker is hand-made (its options come from GET /api/meshes).

import { getJSON } from "./api.js";
import { h } from "./dom.js";
import { SchemaForm } from "./schema-form.js";
import { TechniqueList } from "./technique-list.js";
import { uniformSchema } from "./uniform-annotations.js";

export class ControlsPanel {
  /**
   * @param techniques [{name, kind, title, description, defaults?}] from GET /api/techniques
   * @param meshes () => {builtin, files, uploads, formats}
   * @param onUpload () => void: open the file picker for a mesh upload
   * @param announce (text) => void: a polite screen-reader message (list moves and removals)
   */
  constructor({ container, doc, schema, techniques, meshes, onUpload, images, onImageUpload, announce }) {
    this.container = container;
    this.doc = doc;
    this.schema = schema;
    this.techniques = new Map(techniques.map((t) => [t.name, t]));
    this.meshes = meshes;
    this.onUpload = onUpload;
    this.images = images || (() => ({ files: [], uploads: [] }));
    this.onImageUpload = onImageUpload || (async () => null);
    this.uniforms = [];
    this.open = new Map([["material", true], ["uniforms", true], ["edges", true], ["mesh", true]]);
    this.form = new SchemaForm(doc, schema, {
      hooks: {
        name: () => null,
        shaders: () => null,
        uniforms: () => null,
        "scene.mesh.source": (ctx) => this.meshPicker(ctx),
        edges: ({ schema, path }) => this.lists.edges.render(schema, path),
        post: ({ schema, path }) => this.lists.post.render(schema, path),
      },
      widget: (schema, path) => (isImageRef(schema) ? this.imagePicker(path) : null),
      unionLabel: (_path, tag) => this.techniques.get(tag)?.title ?? null,
      variantDefaults: (path, tag) => {
        const tech = this.techniques.get(tag);
        if (!tech || !["material", "edges", "post"].includes(path[0])) return null;
        // Full defaults when the server lists them; else {} and the server fills them in.
        return { technique: tag, params: structuredClone(tech.defaults ?? {}) };
      },
    });
    // The pass lists: one component for every kind, its entries' controls from their schemas.
    const list = (kind, noun, plural) =>
      new TechniqueList({ form: this.form, techniques: this.techniques, kind, noun, plural, announce });
    this.lists = { edges: list("edge", "edge pass", "edge passes"), post: list("post", "post pass", "post passes") };
  }

  /** Rebuild every section (a preset loaded, a technique switched, a list item added). The
   * focused control keeps the focus: the same field's control of the same kind takes it back,
   * with its caret and selection (a rebuild would drop the focus to <body>). */
  rebuild() {
    if (!this.doc.preset) return;
    const scroll = this.container.parentElement.scrollTop;
    const focus = focusOf(this.container);
    this.form.reset();
    const props = this.form.deref(this.schema).properties;
    const scene = this.form.deref(props.scene).properties;
    const sections = [
      this.section("material", "Material", "", [this.form.field(props.material, ["material"], "")]),
      this.uniformsSection(),
      ...["edges", "post"].map((key) => this.listSection(key, props[key])),
      this.section("mesh", "Mesh", "", this.form.fields(scene.mesh, ["scene", "mesh"])),
      this.section("camera", "Camera & lights", "drag the preview", [
        this.form.field(scene.camera, ["scene", "camera"], ""),
        this.form.field(scene.lights, ["scene", "lights"], "lights"),
      ]),
      this.section("scene", "Scene", "", [
        this.form.field(scene.background, ["scene", "background"], "background"),
        this.form.field(scene.material_tints, ["scene", "material_tints"], "material tints"),
      ]),
      this.section("output", "Output", "", [
        this.form.field(props.size, ["size"], "size"),
        this.form.field(props.samples, ["samples"], "samples"),
        this.form.field(props.description, ["description"], "description"),
      ]),
    ];
    this.container.replaceChildren(...sections.filter(Boolean));
    this.container.parentElement.scrollTop = scroll;
    this.form.applyRules(); // disabled-with-reason and sibling limits, before the first paint
    if (focus) restoreFocus(this.container, focus);
    if (this.revealUniforms) {
      // A uniform just got its first control: show it (it is below the material's params).
      this.revealUniforms = false;
      this.container.querySelector('[data-section="uniforms"]')?.scrollIntoView({ block: "nearest" });
    }
  }

  refresh() {
    this.form.refresh();
  }

  showErrors(errors) {
    return this.form.showErrors(errors);
  }

  /** A new document: no user uniforms until its shader files are read (setUniforms, which
   * then says whether the panel must be built again: only when the preset has some). Those
   * first ones are not news: the panel does not scroll to them. */
  forgetUniforms() {
    this.uniforms = [];
    this._uniformKey = JSON.stringify([]);
    this._uniformsRead = false;
  }

  /** User uniforms changed (new annotation, new declaration): redraw that section only. */
  setUniforms(list) {
    const first = !this._uniformsRead;
    this._uniformsRead = true;
    const key = JSON.stringify(list.map((u) => [u.name, uniformSchema(u)]));
    if (key === this._uniformKey) return false;
    this._uniformKey = key;
    const known = new Set(this.uniforms.map((u) => u.name));
    this.revealUniforms = !first && list.some((u) => !known.has(u.name));
    this.uniforms = list;
    return true;
  }

  /** Edges or Post: shown whenever the schema has the list, with a hint on the summary (how
   * many entries, or that no technique of the kind exists yet). */
  listSection(key, schema) {
    if (!schema) return null;
    const list = this.lists[key];
    const count = (this.doc.get([key]) || []).length;
    const hint = !list.available().length ? "no techniques yet" : count ? `${count}` : "none";
    return this.section(key, key === "edges" ? "Edges" : "Post", hint, [this.form.field(schema, [key], key)]);
  }

  section(id, title, hint, children) {
    const details = h(
      "details",
      { class: "group", open: this.open.get(id) ?? false, dataset: { section: id } },
      h("summary", {}, title, hint ? h("span", { class: "hint dim" }, hint) : null),
      h("div", { class: "group-body" }, children.filter(Boolean)),
    );
    details.addEventListener("toggle", () => this.open.set(id, details.open));
    if (id === "material") {
      const tech = this.techniques.get(this.doc.get(["material", "technique"]));
      if (tech?.description) details.querySelector("summary").title = tech.description;
    }
    return details;
  }

  uniformsSection() {
    if (!this.uniforms.length) return null;
    const fields = this.uniforms.map((u) => this.form.field(uniformSchema(u), ["uniforms", u.name], u.name));
    return this.section("uniforms", "Uniforms", "from your GLSL", [
      ...fields,
      h("p", { class: "note" }, "Annotate a declaration for a slider: uniform float u_k; // @range 0 1 0.5"),
    ]);
  }

  /** An image reference (file:NAME.png or upload:HASH.png, e.g. an X-toon tone map): pick one
   * the server has, or upload a PNG. */
  imagePicker(path) {
    const { files = [], uploads = [] } = this.images() || {};
    const select = h(
      "select",
      { "aria-label": path.at(-1) },
      h("option", { value: "" }, "none"),
      files.length ? h("optgroup", { label: "textures folder" }, files.map((f) => h("option", { value: f }, f.slice(5)))) : null,
      uploads.length ? h("optgroup", { label: "uploaded" }, uploads.map((f) => h("option", { value: f }, f.slice(7, 19) + "…"))) : null,
    );
    select.addEventListener("change", () => this.doc.set(path, select.value || null, { origin: "controls" }));
    const file = h("input", { type: "file", accept: ".png,image/png", hidden: true });
    file.addEventListener("change", async () => {
      const picked = file.files[0];
      file.value = "";
      const ref = picked ? await this.onImageUpload(picked) : null;
      if (ref) this.doc.set(path, ref, { origin: "upload", structural: true });
    });
    const upload = h("button", { class: "mini", title: "Upload a PNG" }, "upload…");
    upload.addEventListener("click", () => file.click());
    const update = (v) => {
      if (v && ![...select.options].some((o) => o.value === v)) select.append(h("option", { value: v }, v));
      select.value = v || "";
    };
    return { el: h("div", { class: "ctl" }, select, upload, file), update };
  }

  meshPicker({ path }) {
    const { builtin = [], files = [], uploads = [], formats = [] } = this.meshes() || {};
    const current = this.doc.get(path) ?? "builtin:teapot";
    const known = [...builtin, ...files, ...uploads];
    const group = (label, list) =>
      list.length ? h("optgroup", { label }, list.map((m) => h("option", { value: m }, m.replace(/^[a-z]+:/, "")))) : null;
    const select = h(
      "select",
      { "aria-label": "mesh" },
      group("built-in", builtin),
      group("meshes folder", files),
      group("uploaded", uploads),
      known.includes(current) ? null : h("option", { value: current }, current),
    );
    select.value = current;
    select.addEventListener("change", () => {
      const source = select.value;
      this.doc.set(path, source, { origin: "controls" });
    });
    const upload = h(
      "button",
      { class: "mini", title: `Upload a mesh (${formats.join(", ")}), or drop one on the preview` },
      "upload…",
    );
    upload.addEventListener("click", () => this.onUpload());
    // What edge preprocessing finds on this mesh (GET /api/meshes/edges), for the inking passes.
    const counts = h("div", { class: "edge-counts", "aria-live": "polite", title:
      "Edges of the welded mesh by class (crease: face normals more than 60° apart)" });
    let asked = "";
    const showCounts = () => {
      const source = this.doc.get(path) ?? "builtin:teapot";
      const detail = this.doc.get(["scene", "mesh", "detail"]);
      const query = new URLSearchParams({ source });
      if (Number.isInteger(detail)) query.set("detail", String(detail));
      const key = query.toString();
      if (key === asked) return;
      asked = key;
      getJSON(`/api/meshes/edges?${key}`).then((r) => {
        if (asked !== key) return;
        const e = r.edges;
        counts.textContent = `edges ${e.edges} · crease ${e.crease} · border ${e.border} · ` +
          `material ${e.material}` + (e.nonmanifold ? ` · non-manifold ${e.nonmanifold}` : "");
      }, () => { if (asked === key) counts.textContent = ""; });
    };
    const onChange = (ev) => {
      if (!counts.isConnected && asked) { // the panel was rebuilt: this picker is gone
        this.doc.removeEventListener("change", onChange);
        return;
      }
      const changed = (ev.detail?.path || []).join(".");
      if (!changed || changed.startsWith("scene.mesh")) showCounts();
    };
    this.doc.addEventListener("change", onChange);
    const el = h(
      "div",
      { class: "field", dataset: { path: path.join(".") } },
      h("label", { title: "builtin:NAME, file:NAME from the meshes folder, or an upload" }, "source"),
      h("div", { class: "ctl" }, select, upload),
      counts,
    );
    this.form.register(path, (v) => {
      if (v && ![...select.options].some((o) => o.value === v)) select.append(h("option", { value: v }, v));
      select.value = v ?? "builtin:teapot";
      showCounts();
    }, el);
    showCounts();
    return el;
  }
}

const FOCUSABLE = "input, select, textarea, button, summary, [tabindex]";

/** Where the focus is inside `container`, as something that outlives a rebuild: the field (or
 * section) holding it, by its selector, which of that field's focusable elements it is, and
 * its caret. Null when the focus is elsewhere. */
function focusOf(container) {
  const el = document.activeElement;
  if (!el || el === container || !container.contains(el)) return null;
  const anchor = el.closest("[data-path], [data-section]");
  if (!anchor || !container.contains(anchor)) return null;
  const kind = anchor.classList[0] ? `.${CSS.escape(anchor.classList[0])}` : anchor.tagName.toLowerCase();
  const [key, value] = anchor.dataset.path !== undefined ? ["path", anchor.dataset.path] : ["section", anchor.dataset.section];
  let caret = null;
  try {
    if (typeof el.selectionStart === "number") caret = [el.selectionStart, el.selectionEnd, el.selectionDirection];
  } catch {
    /* a type without a caret */
  }
  return {
    selector: `${kind}[data-${key}="${CSS.escape(value)}"]`,
    index: [...anchor.querySelectorAll(FOCUSABLE)].indexOf(el),
    tag: el.tagName,
    type: el.type ?? "",
    caret,
  };
}

function restoreFocus(container, { selector, index, tag, type, caret }) {
  const anchor = container.querySelector(selector);
  if (!anchor) return;
  const el = index < 0 ? anchor : anchor.querySelectorAll(FOCUSABLE)[index];
  if (!el || el.tagName !== tag || (el.type ?? "") !== type || el.disabled) return;
  el.focus({ preventScroll: true });
  if (caret && typeof el.setSelectionRange === "function") {
    try {
      el.setSelectionRange(...caret);
    } catch {
      /* the new value is shorter, or the type has no caret */
    }
  }
}

/** A string schema whose pattern accepts file:….png and upload:….png references. */
function isImageRef(schema) {
  const p = schema.pattern || "";
  return p.includes("upload:") && p.includes("png");
}
