#version 330 core
// Per-pixel post effects fused into one pass, as pmndrs/postprocessing's EffectPass does: each
// effect is a function of the pixel's colour (its library, e.g. post/sepia.glsl), called in
// order on the image's own pixel, so a chain of them reads and writes the image once.
// server/render/fusion.py names the run's libraries (included at "#pragma libraries") and
// writes the defines:
//   FUSED_CHAIN  the calls, e.g. c = q(sepia_effect(c, u_p[0].x, u_p[1].x)); c = ...;
//   FUSED_SLOTS  the length of u_p: each effect's arguments, one vec4 slot per argument;
//   QUANTIZE     what the unfused chain's targets store between two effects, so the pixels are
//                the same: 0 nothing (rgba32f), 1 8-bit steps (RGBA8), half floats (rgba16f)
//                rounded 2 to nearest even or 3 toward zero, as the driver stores them
//                (server/render/store_rounding.py finds out which: llvmpipe truncates).
#if QUANTIZE >= 2
#extension GL_ARB_shading_language_packing : require
#endif
#include "post/source.glsl"
#pragma libraries
in vec2 v_pixel;
uniform vec4 u_p[FUSED_SLOTS];
out vec4 frag_color;

#if QUANTIZE >= 2
// Two floats as an RGBA16F target stores them: packHalf2x16 rounds to nearest even; where the
// driver truncates, a rounded magnitude above the value's steps one half ulp back (the bit
// pattern of a half's magnitude orders like its value).
vec2 half_store(vec2 v) {
    uint bits = packHalf2x16(v);
#if QUANTIZE == 3
    vec2 near = unpackHalf2x16(bits);
    if (abs(near.x) > abs(v.x)) bits -= 1u;
    if (abs(near.y) > abs(v.y)) bits -= 0x10000u;
#endif
    return unpackHalf2x16(bits);
}
#endif

vec4 q(vec4 c) {
#if QUANTIZE == 1
    return floor(clamp(c, 0.0, 1.0) * 255.0 + 0.5) / 255.0;
#elif QUANTIZE >= 2
    return vec4(half_store(c.rg), half_store(c.ba));
#else
    return c;
#endif
}

void main() {
    vec4 c = source_at(v_pixel);
    FUSED_CHAIN
    frag_color = c;
}
