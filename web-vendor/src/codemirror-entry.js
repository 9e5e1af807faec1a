// The one module the page imports for its editor: CodeMirror 6 pieces re-exported from pinned
// packages, bundled by scripts/build-vendor.sh into web/vendor/codemirror.js. Only what
// web/js/editor.js and web/js/glsl-language.js use is exported, so the bundle stays small.
export { EditorState, Compartment, StateEffect, StateField } from "@codemirror/state";
export {
  EditorView,
  keymap,
  lineNumbers,
  highlightActiveLine,
  highlightActiveLineGutter,
  highlightSpecialChars,
  drawSelection,
  dropCursor,
  rectangularSelection,
  crosshairCursor,
} from "@codemirror/view";
export {
  StreamLanguage,
  LanguageSupport,
  HighlightStyle,
  syntaxHighlighting,
  indentOnInput,
  bracketMatching,
  foldGutter,
  foldKeymap,
  indentUnit,
} from "@codemirror/language";
export { defaultKeymap, history, historyKeymap, indentWithTab } from "@codemirror/commands";
export { searchKeymap, highlightSelectionMatches } from "@codemirror/search";
export {
  autocompletion,
  completionKeymap,
  closeBrackets,
  closeBracketsKeymap,
} from "@codemirror/autocomplete";
export { linter, lintGutter, setDiagnostics, forceLinting, diagnosticCount } from "@codemirror/lint";
export { clike } from "@codemirror/legacy-modes/mode/clike";
export { oneDark, oneDarkHighlightStyle, oneDarkTheme } from "@codemirror/theme-one-dark";
export { tags } from "@lezer/highlight";
