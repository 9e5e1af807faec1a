// The page while it boots: until main.js has fetched what the server knows, wired
// every part and built the first preset's panel, the main regions say aria-busy, the layout is
// inert, the actions wired at boot ([data-boot] in index.html) are disabled and #boot-status says
// what is loading. A failed fetch says which one failed and why, and offers a retry; nothing is
// enabled before it works.

import { ApiError, getJSON } from "./api.js";
import { $ } from "./dom.js";

const REGIONS = ["side", "stage", "code"];

/** Busy (the state index.html starts in) or ready: ready enables every [data-boot] control. */
export function setBusy(busy) {
  for (const id of REGIONS) $(id).setAttribute("aria-busy", String(busy));
  $("layout").inert = busy;
  for (const el of document.querySelectorAll("[data-boot]")) el.disabled = busy;
  const status = $("boot-status");
  status.hidden = !busy;
  status.classList.remove("error");
  $("boot-retry").hidden = true;
  if (busy) $("boot-text").textContent = "Loading…";
}

/** Say what failed (the page stays busy) and resolve once Retry is clicked; `onRetry` runs
 * first when given. */
export function bootFailed(text, onRetry = null) {
  const status = $("boot-status");
  const retry = $("boot-retry");
  status.hidden = false;
  status.classList.add("error");
  $("boot-text").textContent = text;
  retry.hidden = false;
  retry.focus();
  return new Promise((resolve) => {
    retry.onclick = () => {
      retry.onclick = null;
      retry.hidden = true;
      status.classList.remove("error");
      $("boot-text").textContent = "Loading…";
      onRetry?.();
      resolve();
    };
  });
}

/** GET every `{key: [url, what]}` at once and resolve to `{key: json}`. While any fails, the
 * first failure is shown ("Could not load the techniques (GET /api/techniques): 503 …") and the
 * whole set is asked again on Retry. */
export async function fetchAll(wanted) {
  for (;;) {
    const entries = Object.entries(wanted);
    const results = await Promise.allSettled(entries.map(([, [url]]) => getJSON(url)));
    const failed = results.findIndex((r) => r.status === "rejected");
    if (failed < 0) return Object.fromEntries(entries.map(([key], i) => [key, results[i].value]));
    const [url, what] = entries[failed][1];
    const err = results[failed].reason;
    const code = err instanceof ApiError && err.status && !err.message.startsWith(String(err.status));
    const status = code ? `${err.status} ` : "";
    await bootFailed(`Could not load ${what} (GET ${url}): ${status}${err.message}`);
  }
}
