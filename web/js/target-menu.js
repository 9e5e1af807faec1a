// The pass inspector's menu: every render target the open preset has, as the server names
// them (POST /api/targets: server/targets.py's frame_targets, the one place that names
// targets). Asked again when an edge or post entry changes, a little after the last change
// (a slider drag sends many); an answer for an older preset is dropped.

import { postJSON } from "./api.js";
import { h } from "./dom.js";

const DELAY_MS = 60;

export class TargetMenu {
  constructor(select, { doc }) {
    this.select = select;
    this.doc = doc;
    this.asked = 0;
    this.shown = "";
    this.timer = null;
    this.pending = false; // a list is being asked for (the browser tests wait on it)
    this.settled = Promise.resolve();
    this.resolve = null;
  }

  /** Ask for the list soon; the menu keeps its choice when the new list still has it. The
   * promise resolves once the menu shows the list for the preset as it is now. */
  update() {
    if (!this.pending) this.settled = new Promise((resolve) => (this.resolve = resolve));
    this.pending = true;
    clearTimeout(this.timer);
    this.timer = setTimeout(() => {
      this.timer = null;
      this.fetch();
    }, DELAY_MS);
    return this.settled;
  }

  async fetch() {
    const ask = ++this.asked;
    const preset = this.doc.preset;
    let targets = null;
    try {
      targets = preset ? (await postJSON("/api/targets", preset)).targets : null;
    } catch {
      // A preset the server refuses keeps the menu as it was; the preview says what is wrong.
    }
    if (ask !== this.asked || this.timer !== null) return; // a newer edit asked again
    this.pending = false;
    if (targets) this.show(targets);
    this.resolve?.();
  }

  show(targets) {
    const names = JSON.stringify(targets);
    if (names === this.shown) return; // touch the menu only when the list changes
    this.shown = names;
    const keep = targets.some((t) => t.name === this.select.value) ? this.select.value : "final";
    this.select.replaceChildren(...targets.map((t) => h("option", { value: t.name, title: t.title }, t.name)));
    this.select.value = keep;
  }
}
