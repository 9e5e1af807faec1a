// The contact-sheet view beside the preview: sweep one or two numeric parameters of the open
// preset through POST /api/sheet and show the labelled sheet (server/api/routes/sheet.py) at 1:1,
// panned and zoomed (sheet-viewer.js); a click on a cell opens its values in the document (one
// undoable step), so the preview and the controls show that cell. Built here, so index.html
// only holds the button that opens it.

import { ApiError } from "./api.js";
import { toast } from "./dialogs.js";
import { clone, h } from "./dom.js";
import { SheetViewer } from "./sheet-viewer.js";

/** Every numeric leaf of the preset as a dotted path (list items by index). */
export function numericPaths(value, prefix = "", out = []) {
  if (typeof value === "number") out.push(prefix);
  else if (Array.isArray(value)) value.forEach((v, i) => numericPaths(v, `${prefix}.${i}`, out));
  else if (value && typeof value === "object") {
    for (const [k, v] of Object.entries(value)) numericPaths(v, prefix ? `${prefix}.${k}` : k, out);
  }
  return out.filter((p) => p && !p.startsWith("size") && !p.startsWith("samples"));
}

function axisRow(n, list) {
  const path = h("input", { list: list.id, placeholder: n === 0 ? "material.params.threshold" : "(optional) second path", "aria-label": `axis ${n + 1} path`, size: 28 });
  const from = h("input", { type: "number", step: "any", value: "0", "aria-label": `axis ${n + 1} from`, style: { width: "5em" } });
  const to = h("input", { type: "number", step: "any", value: "1", "aria-label": `axis ${n + 1} to`, style: { width: "5em" } });
  const steps = h("input", { type: "number", min: "1", max: "9", value: n === 0 ? "5" : "3", "aria-label": `axis ${n + 1} steps`, style: { width: "3.5em" } });
  const row = h("div", { class: "inline" }, path, " from ", from, " to ", to, " in ", steps);
  return { row, axis: () => path.value.trim() && { path: path.value.trim(), range: [Number(from.value), Number(to.value), Number(steps.value)] } };
}

export class SheetView {
  constructor({ button, preview, doc, target, time }) {
    this.preview = preview;
    this.doc = doc;
    this.target = target;
    this.time = time;
    this.record = null; // the sheet's JSON index (axes, cells with their boxes)
    const list = h("datalist", { id: "sheet-paths" });
    this.list = list;
    this.axes = [axisRow(0, list), axisRow(1, list)];
    this.status = h("div", { id: "sheet-status", class: "small dim", role: "status" });
    this.cellInfo = h("div", { id: "sheet-cell", class: "small sheet-cell" });
    this.viewer = new SheetViewer({
      onPick: (cell) => this.openCell(cell),
      onHover: (cell) => (this.cellInfo.textContent = cell ? `${this.describe(cell)} · click to open it` : ""),
    });
    this.run = h("button", { id: "btn-sheet-render", class: "primary", onclick: () => this.render() }, "Render sheet");
    this.panel = h(
      "section",
      { id: "sheet-view", class: "sheet-view", "aria-label": "contact sheet", hidden: true },
      h("b", {}, "Contact sheet: columns, then rows"),
      list, this.axes.map((a) => a.row),
      h("div", { class: "inline" }, this.run, h("label", { class: "inline" }, h("span", {}, "zoom"), this.viewer.zoomSelect)),
      this.status, this.cellInfo, this.viewer.el,
    );
    button.addEventListener("click", () => this.toggle());
  }

  /** "threshold 0.3 · highlight threshold 0.75": a cell's values by the names of their axes. */
  describe(cell) {
    const paths = (this.record?.axes || []).map((a) => a.path);
    return cell.labels.map((label, i) => `${(paths[i] || "").split(".").pop().replaceAll("_", " ")} ${label}`).join(" · ");
  }

  /** Open a cell: its values set in the document as one step (Ctrl+Z goes back), and the first
   * swept parameter's control brought into view. */
  openCell(cell) {
    const entries = Object.entries(cell.values || {});
    for (const [path, value] of entries) {
      const keys = path.split(".").map((k) => (/^\d+$/.test(k) ? Number(k) : k));
      const structural = value !== null && typeof value === "object";
      this.doc.set(keys, clone(value), { structural, origin: "sheet" });
    }
    this.status.textContent = `Opened ${this.describe(cell)} (Ctrl+Z goes back)`;
    requestAnimationFrame(() => {
      const field = entries.length && document.querySelector(`.field[data-path="${CSS.escape(entries[0][0])}"]`);
      if (!field) return;
      for (let el = field.closest("details"); el; el = el.parentElement?.closest("details")) el.open = true;
      field.scrollIntoView({ block: "nearest" });
      field.classList.remove("flash");
      void field.offsetWidth; // restart the highlight
      field.classList.add("flash");
    });
  }

  toggle() {
    if (!this.panel.isConnected) {
      // First opening: the preview and the sheet side by side in a row of the stage's column
      // (done only now, so a page that never opens the sheet keeps its layout untouched).
      const row = h("div", { id: "stage-row", style: { display: "flex", flex: "1", minHeight: "0", minWidth: "0" } });
      this.preview.replaceWith(row);
      row.append(this.preview, this.panel);
    }
    this.panel.hidden = !this.panel.hidden;
    if (!this.panel.hidden) {
      this.list.replaceChildren(...numericPaths(this.doc.preset || {}).map((p) => h("option", { value: p })));
      this.viewer.layout();
    }
  }

  async render() {
    const params = this.axes.map((a) => a.axis()).filter(Boolean);
    if (!params.length) return toast("Name a parameter path to sweep", "error");
    const body = { preset: this.doc.preset, params, cell_size: [128, 128], target: this.target(), time: this.time(), format: "json" };
    this.run.disabled = true;
    this.status.textContent = "rendering…";
    try {
      const reply = await fetch("/api/sheet", { method: "POST", headers: { "Content-Type": "application/json" }, body: JSON.stringify(body) });
      if (!reply.ok) throw new ApiError(reply.status, (await reply.json().catch(() => ({}))).detail);
      const record = await reply.json();
      const failed = record.cells.filter((c) => c.status !== 200).length;
      const png = await fetch(record.sheet);
      if (!png.ok) throw new ApiError(png.status, "the sheet is no longer kept; render it again");
      this.record = record;
      this.viewer.show(await createImageBitmap(await png.blob()), record.cells);
      this.status.textContent = `${record.cells.length} cells${failed ? `, ${failed} failed` : ""}: drag to pan, wheel to zoom, click a cell to open it`;
    } catch (err) {
      this.status.textContent = err.message;
      toast(`Sheet: ${err.message}`, "error");
    } finally {
      this.run.disabled = false;
    }
  }
}
