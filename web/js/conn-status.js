// The header's connection figure: the stream's state (connecting, live, closed), except that a
// live stream whose preview shows a stale frame (the last good image, after an error) says
// "stale" — "live" there would claim the image answers the current state when it does not.

import { setText } from "./dom.js";

const STALE_TITLE = "Connected, but the preview shows the last good frame: the newest state failed (see the message under the image)";

export function installConnStatus({ el, stream, preview }) {
  let conn = { state: stream.state || "connecting", reason: "" };
  const show = () => {
    const stale = conn.state === "live" && preview.dataset.state === "stale";
    const state = stale ? "stale" : conn.state;
    if (el.dataset.state !== state) el.dataset.state = state;
    setText(el, stale ? "stale" : conn.state === "closed" && conn.reason ? conn.reason : conn.state);
    const title = stale ? STALE_TITLE : "Live stream";
    if (el.title !== title) el.title = title;
  };
  stream.addEventListener("status", (e) => {
    conn = e.detail;
    show();
  });
  new MutationObserver(show).observe(preview, { attributes: true, attributeFilter: ["data-state"] });
  show();
}
