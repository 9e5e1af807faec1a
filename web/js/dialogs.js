// Modal questions as <dialog>s (not window.prompt/confirm: those block the page and look foreign),
// and transient toasts.

import { $, h } from "./dom.js";

/** Ask for a preset name; resolves to the name or null. `validate(name)` may return an error. */
export function askName({ title, value, ok = "Save", validate = () => "" }) {
  const dialog = $("dlg-name");
  const input = $("dlg-name-input");
  const error = $("dlg-name-error");
  $("dlg-name-title").textContent = title;
  $("dlg-name-ok").textContent = ok;
  input.value = value;
  error.textContent = "";
  const check = () => {
    const message = input.validity.valid ? validate(input.value) : input.title;
    error.textContent = input.value ? message : "";
    $("dlg-name-ok").disabled = Boolean(message) || !input.value;
  };
  input.oninput = check;
  check();
  return new Promise((resolve) => {
    dialog.onclose = () => resolve(dialog.returnValue === "ok" ? input.value : null);
    dialog.returnValue = "";
    dialog.showModal();
    input.select();
  });
}

/** Resolves true if the person confirmed. */
export function confirmDialog({ title, text, ok = "OK", danger = true }) {
  const dialog = $("dlg-confirm");
  $("dlg-confirm-title").textContent = title;
  $("dlg-confirm-text").textContent = text;
  const button = $("dlg-confirm-ok");
  button.textContent = ok;
  button.className = danger ? "danger" : "primary";
  return new Promise((resolve) => {
    dialog.onclose = () => resolve(dialog.returnValue === "ok");
    dialog.returnValue = "";
    dialog.showModal();
    button.focus();
  });
}

export function toast(message, kind = "info", ms = 3500) {
  const el = h("div", { class: `toast ${kind}`, role: kind === "error" ? "alert" : "status" }, message);
  $("toasts").append(el);
  setTimeout(() => el.remove(), kind === "error" ? ms * 2 : ms);
  return el;
}
