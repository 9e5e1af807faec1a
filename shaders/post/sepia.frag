#version 330 core
// Sepia: colour-space conversion by the customary sepia-tone matrix (rows give R', G', B'),
//     R' = 0.393 R + 0.769 G + 0.189 B
//     G' = 0.349 R + 0.686 G + 0.168 B
//     B' = 0.272 R + 0.534 G + 0.131 B
// clamped to 0..ceiling (its rows sum past 1: bright colours saturate to cream; u_ceiling is 1 on
// an 8-bit frame and unbounded on an HDR one), then mixed from the input by u_amount.
// GLSL's mat3 constructor takes columns, so the matrix is written transposed (post/sepia.glsl).
#include "post/source.glsl"
#include "post/sepia.glsl"
in vec2 v_pixel;
uniform float u_amount;
uniform float u_ceiling;
out vec4 frag_color;

void main() {
    frag_color = sepia_effect(source_at(v_pixel), u_amount, u_ceiling);
}
