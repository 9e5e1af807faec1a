// A new shader file from the page: its text lives in the preset's `shaders` map under the new
// path (so it is saved, exported and rendered like any override), and it may replace a stage of
// the active techniques through the preset's `stages` map ({stage file: new file}, same suffix).
// It starts as a copy of the stage it replaces (as edited), or as a small template.

import { h } from "./dom.js";

const PATH_RE = /^[A-Za-z0-9_-]{1,64}(\/[A-Za-z0-9_-]{1,64}){0,7}\.(vert|frag|geom|glsl)$/; // shader_source.py
const TEMPLATES = {
  frag: "#version 330 core\n#include \"lib/scene.glsl\"\n\nout vec4 frag_color;\n\nvoid main() {\n    frag_color = vec4(gl_FragCoord.xy / u_resolution, 0.5 + 0.5 * sin(u_time), 1.0);\n}\n",
  vert: "#version 330 core\n#include \"lib/scene.glsl\"\n\nin vec3 in_position;\n\nvoid main() {\n    gl_Position = u_proj * u_view * u_model * vec4(in_position, 1.0);\n}\n",
  geom: "#version 330 core\nlayout(triangles) in;\nlayout(triangle_strip, max_vertices = 3) out;\n\nvoid main() {\n    for (int i = 0; i < 3; i++) {\n        gl_Position = gl_in[i].gl_Position;\n        EmitVertex();\n    }\n    EndPrimitive();\n}\n",
  glsl: "// A library file: #include \"PATH\" it from a stage.\n",
};
const suffix = (path) => path.split(".").pop();

export class NewShaderFile {
  constructor({ doc, tabs, editor, catalogue, anchor }) {
    this.doc = doc;
    this.tabs = tabs;
    this.editor = editor;
    this.catalogue = catalogue;
    this.button = h("button", {
      id: "btn-new-file",
      class: "new-file",
      title: "A new shader file, saved in the preset; it may replace a stage of the techniques",
      onclick: () => this.open(),
    }, "new");
    anchor.after(this.button);
    this.pathInput = h("input", { id: "new-file-path", required: true, placeholder: "my/bands.frag", "aria-label": "path" });
    this.stageSelect = h("select", { id: "new-file-stage", "aria-label": "replaces stage" });
    this.error = h("p", { class: "warn small", id: "new-file-error" });
    this.list = h("ul", { class: "stage-list small", id: "stage-list" });
    this.dialog = h(
      "dialog",
      { id: "dlg-new-file", "aria-label": "new shader file" },
      h(
        "form",
        { method: "dialog", onsubmit: (e) => this._submit(e) },
        h("h3", {}, "New shader file"),
        h("label", {}, "Path under shaders/ ", this.pathInput),
        h("label", {}, "Replaces the stage ", this.stageSelect),
        h("p", { class: "small dim" },
          "The file is kept in the preset (its shaders map). Replacing a stage sets preset.stages: " +
            "every program of the techniques that uses that stage file is built from the new file; it starts as a copy of it."),
        this.list,
        this.error,
        h("menu", {},
          h("button", { value: "cancel", formnovalidate: true, type: "button", onclick: () => this.dialog.close() }, "Cancel"),
          h("button", { value: "ok", class: "primary", id: "new-file-ok" }, "Create")),
      ),
    );
    document.body.append(this.dialog);
    this.pathInput.addEventListener("input", () => this._fillStages());
  }

  open() {
    this.pathInput.value = "";
    this.error.textContent = "";
    this._fillStages();
    this._fillList();
    this.dialog.showModal();
    this.pathInput.focus();
  }

  _stageFiles() {
    return [...new Set(this.tabs.techniqueFiles())].filter((f) => !f.endsWith(".glsl"));
  }

  _fillStages() {
    const want = suffix(this.pathInput.value || "x.frag");
    const keep = this.stageSelect.value;
    const options = this._stageFiles()
      .filter((f) => suffix(f) === want)
      .map((f) => h("option", { value: f }, f));
    this.stageSelect.replaceChildren(h("option", { value: "" }, "none (use it by #include or later)"), ...options);
    if ([...this.stageSelect.options].some((o) => o.value === keep)) this.stageSelect.value = keep;
  }

  _fillList() {
    const stages = this.doc.get(["stages"]) || {};
    const rows = Object.entries(stages).map(([stage, path]) =>
      h("li", {}, `${stage} → ${path} `,
        h("button", {
          type: "button",
          class: "icon",
          "aria-label": `Stop replacing ${stage}`,
          title: "Build this stage from its own file again",
          onclick: () => {
            const next = { ...(this.doc.get(["stages"]) || {}) };
            delete next[stage];
            this.doc.set(["stages"], next, { origin: "editor" });
            this._fillList();
          },
        }, "×")),
    );
    this.list.replaceChildren(...(rows.length ? [h("li", { class: "dim" }, "Stages replaced now:"), ...rows] : []));
  }

  async _submit(e) {
    e.preventDefault();
    const path = this.pathInput.value.trim();
    const shaders = { ...(this.doc.get(["shaders"]) || {}) };
    if (!PATH_RE.test(path)) {
      this.error.textContent = "Use a relative path like my/bands.frag: parts of letters, digits, '_' and '-', ending in .vert, .frag, .geom or .glsl.";
      return;
    }
    if (path in shaders || this.catalogue.files.some((f) => f.path === path)) {
      this.error.textContent = `${path} exists already: open it with + file.`;
      return;
    }
    const stage = this.stageSelect.value;
    let text = TEMPLATES[suffix(path)].replace("PATH", path);
    if (stage) text = this.editor.getText(stage) ?? (await this.catalogue.diskText(stage).catch(() => text));
    this.doc.set(["shaders"], { ...shaders, [path]: text }, { origin: "editor" });
    if (stage) this.doc.set(["stages"], { ...(this.doc.get(["stages"]) || {}), [stage]: path }, { origin: "editor" });
    this.dialog.close();
    await this.tabs.sync();
    this.editor.select(path);
  }
}
