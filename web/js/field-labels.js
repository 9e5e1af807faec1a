// Field labels: what a schema's names read as on the page. Below the form, its field rules and
// the history list, which all show these names.

/** 'lit_color' -> 'lit color': the schema's own names, which the shaders and docs use. */
export function labelOf(name) {
  return String(name).replace(/_/g, " ");
}
