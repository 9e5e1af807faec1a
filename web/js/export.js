// Export: the frame on screen as the server's own PNG bytes (a draft frame is rendered in full
// first), its visible edges as an SVG or PDF drawing, and a curl command that renders the same
// frame through the REST API (POST /api/render needs no token: it changes nothing).

import { renderPreset } from "./api.js";
import { toast } from "./dialogs.js";

function save(blob, filename) {
  const url = URL.createObjectURL(blob);
  const a = Object.assign(document.createElement("a"), { href: url, download: filename });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
}

/** Download the preset's visible edges as vectors (POST /api/render?format=svg|pdf), or a
 * target's stored values as OpenEXR (format=exr, with its target). */
export async function downloadVector({ preset, time, format, filename, target = "final" }) {
  let reply;
  try {
    reply = await renderPreset(preset, { format, time: String(time), target });
  } catch (e) {
    toast(`Could not export ${format.toUpperCase()}: ${e.message}`, "error");
    return;
  }
  save(await reply.blob(), filename);
}

/** Download the frame on screen; a draft (drawn while dragging) is rendered in full first. */
export async function downloadPng({ blob, meta, preset, target, time, filename }) {
  if (!blob) {
    toast("No frame yet", "error");
    return;
  }
  if (meta?.draft) {
    try {
      blob = await (await renderPreset(preset, { target, time: String(time) })).blob();
    } catch (e) {
      toast(`Could not render the full frame (${e.status ?? e.message})`, "error");
      return;
    }
  }
  save(blob, filename);
}

/** A POSIX shell command: the preset JSON goes through a quoted here-document, so no quoting
 * of its contents is needed (JSON.stringify never writes a raw newline, so the JSON is one line
 * and cannot end the here-document early). */
export function curlCommand({ preset, target, time, origin = location.origin }) {
  const query = new URLSearchParams({ target, time: String(Number(time.toFixed(4))) });
  const out = `${preset.name || "frame"}-${target}.png`;
  return [
    `curl -sS --fail-with-body -X POST '${origin}/api/render?${query}' \\`,
    `  -H 'Content-Type: application/json' --data-binary @- -o '${out}' <<'TOONLAB_PRESET'`,
    JSON.stringify(preset),
    "TOONLAB_PRESET",
  ].join("\n");
}

export async function copyText(text) {
  try {
    await navigator.clipboard.writeText(text);
    return true;
  } catch {
    // No clipboard permission (an insecure origin, a headless browser): a selectable fallback.
    const area = Object.assign(document.createElement("textarea"), { value: text });
    document.body.append(area);
    area.select();
    const ok = document.execCommand?.("copy") ?? false;
    area.remove();
    return ok;
  }
}
