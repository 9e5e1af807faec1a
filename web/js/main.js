// Boot and wiring: fetch what the server knows (techniques, schema, meshes, shader files,
// presets), make the parts, connect the stream, open the preset the URL names. Each part lives in
// its own module; this file only connects them and holds the page-wide keys.

import { getJSON, token, tokenMissing, uploadImage, uploadMesh } from "./api.js";
import { CameraController } from "./camera.js";
import { installConnStatus } from "./conn-status.js";
import { ControlsPanel } from "./controls.js";
import { toast } from "./dialogs.js";
import { $, canonical, h } from "./dom.js";
import { ShaderEditor } from "./editor.js";
import { DraftWhileDragging } from "./drafts.js";
import { copyText, curlCommand, downloadPng, downloadVector } from "./export.js";
import { LiveSession } from "./live.js";
import { PresetActions, hashName } from "./preset-actions.js";
import { PresetDocument } from "./preset-document.js";
import { PresetBrowser } from "./presets.js";
import { Preview } from "./preview.js";
import { ShaderCatalogue } from "./shader-files.js";
import { ShaderTabs } from "./shader-tabs.js";
import { SheetView } from "./sheet.js";
import { TargetMenu } from "./target-menu.js";
import { FrameStream, streamUrl } from "./stream.js";
import { EditHistory } from "./history.js";
import { HistoryPanel } from "./history-panel.js";
import { WorkSaver } from "./work-saver.js";
import { installSplitter } from "./splitter.js";
import { Timeline } from "./timeline.js";
import { uniformSchema } from "./uniform-annotations.js";
import { installInspect } from "./inspect.js";
import { describeUpload } from "./mesh-info.js";
import { bootFailed, fetchAll, setBusy } from "./boot.js";

const DEFAULT_PRESET = "cel-two-tone-teapot";

async function boot() {
  if (tokenMissing) toast("No write token in this page: saving and uploads will fail.", "error");
  const catalogue = new ShaderCatalogue();
  // Until the end of boot the page is busy (boot.js): a failed fetch names itself and retries.
  const fetched = await fetchAll({
    techList: ["/api/techniques", "the techniques"],
    schema: ["/api/schema", "the preset schema"],
    presetList: ["/api/presets", "the preset list"],
    meshes: ["/api/meshes", "the mesh list"],
    images: ["/api/images", "the image list"],
    shaders: ["/api/shaders", "the shader files"],
  });
  const { techList, schema, presetList } = fetched;
  let { meshes, images } = fetched;
  catalogue.files = fetched.shaders.files;
  let booting = true;
  const techniques = new Map(techList.techniques.map((t) => [t.name, t]));

  const doc = new PresetDocument();
  const stream = new FrameStream(streamUrl(token));
  const preview = new Preview({
    element: $("preview"),
    canvas: $("frame"),
    statusEl: $("preview-status"),
    fpsEl: $("stat-fps"),
    latencyEl: $("stat-latency"),
    serverEl: $("stat-server"),
  });
  const editor = new ShaderEditor({ tabsEl: $("tabs"), editorsEl: $("editors"), infoEl: $("editor-info") });
  const fileInput = $("mesh-file");
  const controls = new ControlsPanel({
    container: $("controls-body"),
    doc,
    schema,
    techniques: techList.techniques,
    meshes: () => meshes,
    onUpload: () => fileInput.click(),
    images: () => images,
    announce: (text) => {
      // Cleared first so that the same words twice (two moves) are read twice.
      $("sr-status").textContent = "";
      requestAnimationFrame(() => ($("sr-status").textContent = text));
    },
    onImageUpload: async (file) => {
      try {
        const info = await uploadImage(file);
        images = await getJSON("/api/images");
        toast(`${file.name}: ${info.width ?? "?"}×${info.height ?? "?"}`, "ok");
        return info.image;
      } catch (err) {
        toast(`Upload failed: ${err.message}`, "error");
        return null;
      }
    },
  });
  const timeline = new Timeline({
    root: $("timeline"),
    playButton: $("btn-play"),
    scrub: $("time-scrub"),
    readout: $("time-readout"),
  });
  const browser = new PresetBrowser({ list: $("preset-list"), filter: $("preset-filter"), broken: $("preset-broken") });
  const camera = new CameraController({
    element: $("preview"),
    canvas: $("frame"),
    doc,
    gizmo: $("light-gizmo"),
    onTool: (tool) => {
      for (const name of ["orbit", "pan", "light"]) $(`tool-${name}`).setAttribute("aria-pressed", String(name === tool));
    },
  });
  const targetSelect = $("target-select");
  const live = new LiveSession({
    doc,
    stream,
    preview,
    editor,
    controls,
    timeline,
    getTarget: () => targetSelect.value || "final",
    onFirstFrame: () => browser.showThumbnails(),
    draft: new DraftWhileDragging({ toggle: $("draft-toggle"), onRelease: () => live.changed() }),
  });
  const tabs = new ShaderTabs({
    doc,
    editor,
    catalogue,
    techniques,
    openSelect: $("open-file"),
    revertButton: $("btn-revert-file"),
    onDerived: ({ uniforms, animated }) => {
      timeline.setAnimated(animated);
      applyUserUniforms(uniforms);
    },
  });
  preview.onFit = () => camera.drawGizmo();
  // Edits still in the editor's debounce reach the document before a switch or a save asks
  // whether it is dirty (else an edit made just before clicking another preset was dropped).
  const settle = async () => {
    editor.flush();
    await tabs.settled;
  };
  const actions = new PresetActions({ doc, browser, editor, settle, beforeOpen: () => preview.setState("waiting") });
  const history = new EditHistory({ doc });
  const historyPanel = new HistoryPanel({ history, after: document.querySelector('#topbar .toolbar[aria-label="preset"]') });
  Object.assign(historyPanel.menuButton, { disabled: true }).dataset.boot = ""; // enabled by setBusy(false)
  const saver = new WorkSaver({ doc, editor });
  // An undo, a redo or a restore can change shader overrides: the tabs show them.
  doc.addEventListener("change", (e) => e.detail.path[0] === "shaders" && e.detail.origin !== "editor" && tabs.sync());

  /** User uniforms get controls; a newly declared one gets its default written into the
   * preset, so the first frame uses the annotated value rather than GL's 0. Values of uniforms
   * no longer declared are left alone (the server skips undeclared names; deleting them would
   * make a freshly opened preset dirty). */
  function applyUserUniforms(list) {
    const supported = Boolean(controls.form.deref(schema).properties?.uniforms);
    const shown = supported ? list : [];
    const changed = controls.setUniforms(shown);
    const current = doc.get(["uniforms"]) || {};
    const missing = shown.filter((u) => !(u.name in current));
    if (missing.length) {
      const next = { ...current };
      for (const u of missing) next[u.name] = controls.form.defaultsFor(uniformSchema(u));
      doc.set(["uniforms"], next, { origin: "uniforms", structural: true });
    } else if (changed) {
      controls.rebuild();
    }
  }

  const targetMenu = new TargetMenu(targetSelect, { doc });
  const updateTargets = () => targetMenu.update();

  function updateTitle() {
    $("doc-name").textContent = doc.name || "—";
    $("doc-name").title = doc.name ? `${doc.name}: the open preset (the URL names it)` : ""; // it may be cut off
    $("doc-dirty").hidden = !doc.dirty;
    document.title = `${doc.dirty ? "● " : ""}${doc.name || "toonlab"} · toonlab`;
    $("btn-save").disabled = booting || !doc.preset;
  }

  // -- document events ------------------------------------------------------------------------
  let rebuildQueued = false;
  let refreshQueued = false;
  doc.addEventListener("load", () => {
    // Built once for the new document: its user uniforms are not known until its
    // shader files are read, so none are shown yet; the panel is built again only when the
    // preset has some (a rebuild that keeps the focus). Before, a second build came for every
    // preset, often after the first frame, and took the focus away.
    controls.forgetUniforms();
    controls.rebuild();
    updateTargets();
    updateTitle();
    tabs.extra.clear();
    tabs.sync({ reset: true });
    live.changed();
  });
  doc.addEventListener("change", (e) => {
    const { path, structural, origin } = e.detail;
    if (structural && !rebuildQueued) {
      rebuildQueued = true;
      queueMicrotask(() => {
        rebuildQueued = false;
        controls.rebuild();
      });
    } else if (origin !== "controls" && !refreshQueued) {
      refreshQueued = true;
      requestAnimationFrame(() => {
        refreshQueued = false;
        controls.refresh();
      });
    }
    let targets = null;
    if (structural && ["material", "edges", "post"].includes(path[0])) {
      targets = updateTargets();
      tabs.sync();
    } else if (["edges", "post"].includes(path[0])) {
      targets = updateTargets(); // a mode may add or drop a pass (a technique's target_when)
    }
    if (origin !== "camera") camera.drawGizmo();
    // Viewing another target than the final image: the edit may remove it, so the next frame
    // waits for the new list (the menu falls back to final when its target is gone).
    if (targets && targetSelect.value !== "final") targets.then(() => live.changed());
    else live.changed();
  });
  doc.addEventListener("dirty", updateTitle);

  // -- stream events --------------------------------------------------------------------------
  installConnStatus({ el: $("conn"), stream, preview: $("preview") }); // "stale" while it is
  stream.addEventListener("changed", async (e) => {
    const { kind, path } = e.detail;
    if (kind === "shader") {
      if (await tabs.reloadFromDisk(path)) toast(`Reloaded ${path} from disk`);
    } else if (kind === "preset") {
      await actions.refreshList().catch(() => {});
      browser.refreshThumbnails();
      if (path !== doc.name) return;
      // A file that is gone (the newest listing lacks it) is not asked for: this page deleted it
      // and is opening the neighbour, or it was deleted on disk and the page keeps it open.
      if (!actions.listed(path)) {
        if (!actions.deletedHere(path)) {
          doc.markUnsaved();
          toast(`${path} was deleted on disk; Save writes it back`, "error");
        }
        return;
      }
      const onDisk = await getJSON(`/api/presets/${encodeURIComponent(path)}`).catch(() => null);
      // Our own save comes back as a change too: nothing to do when the file is what we saved.
      if (!onDisk || canonical(onDisk) === doc.savedText) return;
      if (doc.dirty) {
        toast(`${path} changed on disk; you have unsaved edits (saving will replace it)`, "error");
      } else {
        doc.load(onDisk);
        toast(`Reloaded ${path}: it changed on disk`);
      }
    }
  });

  // -- toolbar --------------------------------------------------------------------------------
  $("btn-save").addEventListener("click", () => actions.save());
  $("btn-save-as").addEventListener("click", () => actions.saveAs());
  $("btn-duplicate").addEventListener("click", () => actions.duplicate());
  $("btn-delete").addEventListener("click", () => actions.remove());
  $("btn-help").addEventListener("click", () => $("dlg-help").showModal());
  targetSelect.addEventListener("change", () => live.changed());
  for (const name of ["orbit", "pan", "light"]) $(`tool-${name}`).addEventListener("click", () => camera.setTool(name));
  $("btn-reset-camera").addEventListener("click", () => camera.reset());
  $("btn-export-png").addEventListener("click", () => {
    const meta = preview.lastMeta;
    const target = meta?.target || targetSelect.value;
    downloadPng({
      blob: preview.lastBlob,
      meta,
      preset: doc.preset,
      target,
      time: meta?.time ?? timeline.time,
      filename: `${doc.name || "frame"}-${target}.png`,
    });
  });
  // EXR where the view shows a float target (the frame's meta says what its texels hold).
  const exrButton = $("btn-export-exr");
  preview.el.addEventListener("painted", (e) => {
    // Set only when it changes: a frame arrives on every drag step, and an attribute set to
    // the value it had still costs the panel a style pass.
    const hidden = !String(e.detail.meta.precision ?? "").startsWith("float");
    if (exrButton.hidden !== hidden) exrButton.hidden = hidden;
  });
  exrButton.addEventListener("click", () => {
    const target = preview.lastMeta?.target || targetSelect.value;
    const time = preview.lastMeta?.time ?? timeline.time;
    downloadVector({ preset: doc.preset, time, format: "exr", target, filename: `${doc.name || "frame"}-${target}.exr` });
  });
  for (const format of ["svg", "pdf"]) {
    $(`btn-export-${format}`).addEventListener("click", () =>
      downloadVector({ preset: doc.preset, time: timeline.time, format, filename: `${doc.name || "frame"}.${format}` }),
    );
  }
  const sheet = new SheetView({ button: $("btn-sheet"), preview: $("preview"), doc, target: () => targetSelect.value, time: () => timeline.time });
  $("btn-copy-curl").addEventListener("click", async () => {
    const text = curlCommand({ preset: doc.preset, target: targetSelect.value, time: timeline.time });
    toast((await copyText(text)) ? "curl command copied" : "Could not copy to the clipboard", "ok");
  });
  browser.addEventListener("pick", (e) => actions.open(e.detail.name));
  window.addEventListener("hashchange", () => {
    const name = hashName();
    if (name && name !== doc.name) actions.open(name);
  });

  // -- meshes: pick a file or drop one on the preview -----------------------------------------
  async function upload(file) {
    const ext = file.name.split(".").pop().toLowerCase();
    if (meshes.formats?.length && !meshes.formats.includes(ext)) {
      toast(`${file.name}: use ${meshes.formats.join(", ")}`, "error");
      return;
    }
    const note = toast(`Uploading ${file.name}…`);
    try {
      const info = await uploadMesh(file);
      meshes = await getJSON("/api/meshes");
      doc.set(["scene", "mesh", "source"], info.source, { structural: true, origin: "upload" });
      toast(describeUpload(file.name, info), "ok", 8000);
    } catch (err) {
      toast(`Upload failed: ${err.message}`, "error");
    } finally {
      note.remove();
    }
  }
  fileInput.addEventListener("change", () => {
    if (fileInput.files[0]) upload(fileInput.files[0]);
    fileInput.value = "";
  });
  fileInput.accept = (meshes.formats || []).map((f) => `.${f}`).join(",") || fileInput.accept;
  installDrop($("preview"), $("drop-hint"), upload);

  // -- keys -----------------------------------------------------------------------------------
  window.addEventListener(
    "keydown",
    (e) => {
      const mod = e.ctrlKey || e.metaKey;
      if (mod && e.key.toLowerCase() === "s") {
        e.preventDefault();
        if (e.shiftKey) actions.saveAs();
        else actions.save();
      }
    },
    true,
  );
  $("preview").addEventListener("keydown", (e) => {
    if (e.ctrlKey || e.metaKey || e.altKey) return;
    const key = e.key.toLowerCase();
    const tools = { o: "orbit", p: "pan", l: "light" };
    if (tools[key]) camera.setTool(tools[key]);
    else if (key === "r") camera.reset();
    else if (key === " ") timeline.toggle();
    else return;
    e.preventDefault();
  });
  document.addEventListener("keydown", (e) => {
    if (e.key === "?" && !e.target.closest("input, textarea, select, .cm-editor")) $("dlg-help").showModal();
  });
  window.addEventListener("beforeunload", (e) => {
    if (!doc.dirty) return;
    e.preventDefault();
    e.returnValue = "";
  });
  installSplitter($("splitter"), $("layout"));

  const inspect = installInspect({
    preview, doc, live, tabs, editor, catalogue, targetSelect, timeline,
    stageBar: document.querySelector("#stage .stage-bar"), openFile: $("open-file"), sheetButton: $("btn-sheet"),
  });
  // For the browser tests and the benchmark: the live objects, read-only by convention.
  window.toonlab = {
    doc, stream, preview, editor, controls, tabs, actions, camera, timeline, live, inspect, history, saver,
    targetMenu, sheet,
  };

  // -- go -------------------------------------------------------------------------------------
  browser.setPresets(presetList);
  stream.connect();
  const wanted = hashName();
  const first = [wanted, DEFAULT_PRESET, presetList.presets[0]?.name].find((n) => n && browser.has(n));
  if (wanted && first !== wanted) toast(`No preset named “${wanted}”`, "error");
  if (first) await actions.open(first, { force: true });
  else toast("No presets in the presets folder", "error");
  // Ready: every part wired and the first preset's panel built (the load built it).
  booting = false;
  setBusy(false);
  updateTitle();
}

function installDrop(zone, hint, onFile) {
  let depth = 0;
  const hasFiles = (e) => [...(e.dataTransfer?.types || [])].includes("Files");
  zone.addEventListener("dragenter", (e) => {
    if (!hasFiles(e)) return;
    depth++;
    zone.classList.add("drop-target");
    hint.hidden = false;
  });
  zone.addEventListener("dragover", (e) => {
    if (hasFiles(e)) e.preventDefault();
  });
  const leave = () => {
    depth = 0;
    zone.classList.remove("drop-target");
    hint.hidden = true;
  };
  zone.addEventListener("dragleave", () => {
    if (--depth <= 0) leave();
  });
  zone.addEventListener("drop", (e) => {
    if (!hasFiles(e)) return;
    e.preventDefault();
    leave();
    const file = e.dataTransfer.files[0];
    if (file) onFile(file);
  });
}

boot().catch((err) => {
  console.error(err);
  bootFailed(`toonlab could not start: ${err.message}`, () => location.reload());
});
