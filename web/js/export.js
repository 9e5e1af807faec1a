// Export: the frame on screen as the server's own PNG bytes, and a curl command that renders the
// same frame through the REST API (POST /api/render needs no token: it changes nothing).

import { toast } from "./dialogs.js";

export function downloadPng(blob, filename) {
  if (!blob) {
    toast("No frame yet", "error");
    return;
  }
  const url = URL.createObjectURL(blob);
  const a = Object.assign(document.createElement("a"), { href: url, download: filename });
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(url), 10_000);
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
