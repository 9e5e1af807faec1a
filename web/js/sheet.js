// The contact-sheet view beside the preview: sweep one or two numeric parameters of the open
// preset through POST /api/sheet and show the labelled sheet (server/api/routes/sheet.py).
// Built here, so index.html only holds the button that opens it.

import { ApiError } from "./api.js";
import { toast } from "./dialogs.js";
import { h } from "./dom.js";

const PANEL_STYLE = {
  display: "flex", flexDirection: "column", gap: "6px", padding: "8px", overflow: "auto",
  borderLeft: "1px solid #444", minWidth: "280px", maxWidth: "50%",
};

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
    const list = h("datalist", { id: "sheet-paths" });
    this.list = list;
    this.axes = [axisRow(0, list), axisRow(1, list)];
    this.image = h("img", { id: "sheet-image", alt: "contact sheet", style: { maxWidth: "100%", imageRendering: "pixelated" } });
    this.status = h("div", { id: "sheet-status", class: "small dim", role: "status" });
    this.run = h("button", { id: "btn-sheet-render", class: "primary", onclick: () => this.render() }, "Render sheet");
    this.panel = h(
      "section",
      { id: "sheet-view", "aria-label": "contact sheet", hidden: true, style: PANEL_STYLE },
      h("b", {}, "Contact sheet: columns, then rows"),
      list, this.axes.map((a) => a.row),
      h("div", { class: "inline" }, this.run),
      this.status, this.image,
    );
    button.addEventListener("click", () => this.toggle());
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
      this.image.src = record.sheet;
      this.status.textContent = `${record.cells.length} cells${failed ? `, ${failed} failed` : ""}`;
    } catch (err) {
      this.status.textContent = err.message;
      toast(`Sheet: ${err.message}`, "error");
    } finally {
      this.run.disabled = false;
    }
  }
}
