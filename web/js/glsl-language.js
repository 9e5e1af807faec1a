// GLSL 3.30 for the editor: CodeMirror's C-like stream mode with GLSL's keywords, types and
// built-ins (the legacy "shader" mode stops at GLSL 1.x), a preprocessor hook that also colours
// our #include lines, and completion of built-ins plus words already in the file.

import { LanguageSupport, StreamLanguage, clike } from "/vendor/codemirror.js";

const words = (text) => Object.fromEntries(text.split(/\s+/).filter(Boolean).map((w) => [w, true]));

const KEYWORDS =
  "const uniform buffer shared attribute varying in out inout centroid flat smooth " +
  "noperspective layout precision highp mediump lowp invariant break continue do for while " +
  "switch case default if else discard return struct subroutine";
const TYPES =
  "void bool int uint float double vec2 vec3 vec4 dvec2 dvec3 dvec4 bvec2 bvec3 bvec4 ivec2 " +
  "ivec3 ivec4 uvec2 uvec3 uvec4 mat2 mat3 mat4 mat2x2 mat2x3 mat2x4 mat3x2 mat3x3 mat3x4 " +
  "mat4x2 mat4x3 mat4x4 sampler1D sampler2D sampler3D samplerCube sampler1DShadow " +
  "sampler2DShadow sampler2DArray sampler2DRect sampler2DMS samplerBuffer isampler2D usampler2D " +
  "isampler3D usampler3D";
const BUILTINS =
  "radians degrees sin cos tan asin acos atan sinh cosh tanh asinh acosh atanh pow exp log exp2 " +
  "log2 sqrt inversesqrt abs sign floor trunc round roundEven ceil fract mod modf min max clamp " +
  "mix step smoothstep isnan isinf floatBitsToInt intBitsToFloat length distance dot cross " +
  "normalize faceforward reflect refract matrixCompMult outerProduct transpose determinant " +
  "inverse lessThan lessThanEqual greaterThan greaterThanEqual equal notEqual any all not " +
  "textureSize texture textureProj textureLod textureOffset texelFetch texelFetchOffset " +
  "textureGrad dFdx dFdy fwidth emit EmitVertex EndPrimitive";
const ATOMS =
  "true false gl_Position gl_PointSize gl_ClipDistance gl_FragCoord gl_FrontFacing gl_FragDepth " +
  "gl_PointCoord gl_PrimitiveID gl_VertexID gl_InstanceID gl_Layer gl_in";

function preprocessor(stream) {
  // The whole directive line (with a trailing backslash continuing it) is one meta token.
  if (!stream.sol() && stream.string.slice(0, stream.pos - 1).trim() !== "") return false;
  stream.skipToEnd();
  return "meta";
}

const glslMode = clike({
  name: "glsl",
  keywords: words(KEYWORDS),
  types: words(TYPES),
  builtin: words(BUILTINS),
  blockKeywords: words("for while do if else switch struct"),
  atoms: words(ATOMS),
  indentSwitch: false,
  hooks: { "#": preprocessor },
});

const VOCABULARY = [
  ...KEYWORDS.split(" ").map((label) => ({ label, type: "keyword" })),
  ...TYPES.split(" ").map((label) => ({ label, type: "type" })),
  ...BUILTINS.split(" ").map((label) => ({ label, type: "function" })),
  ...ATOMS.split(" ").map((label) => ({ label, type: "constant" })),
];

function completeGlsl(context) {
  const word = context.matchBefore(/[A-Za-z_]\w*/);
  if (!word || (word.from === word.to && !context.explicit)) return null;
  const seen = new Set(VOCABULARY.map((c) => c.label));
  const local = [];
  const text = context.state.doc.toString();
  for (const m of text.matchAll(/\b[A-Za-z_]\w{2,}\b/g)) {
    if (!seen.has(m[0]) && m.index !== word.from) {
      seen.add(m[0]);
      local.push({ label: m[0], type: "variable" });
    }
  }
  return { from: word.from, options: [...VOCABULARY, ...local], validFor: /^\w*$/ };
}

const language = StreamLanguage.define(glslMode);

export function glsl() {
  return new LanguageSupport(language, [language.data.of({ autocomplete: completeGlsl })]);
}
