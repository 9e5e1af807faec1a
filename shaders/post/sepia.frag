#version 330 core
// Sepia: colour-space conversion by the customary sepia-tone matrix (rows give R', G', B'),
//     R' = 0.393 R + 0.769 G + 0.189 B
//     G' = 0.349 R + 0.686 G + 0.168 B
//     B' = 0.272 R + 0.534 G + 0.131 B
// clamped to 0..ceiling (its rows sum past 1: bright colours saturate to cream; u_ceiling is 1 on
// an 8-bit frame and unbounded on an HDR one), then mixed from the input by u_amount. GLSL's mat3 constructor takes columns, so the matrix is written transposed.
#include "post/source.glsl"
in vec2 v_pixel;
uniform float u_amount;
uniform float u_ceiling;
out vec4 frag_color;

const mat3 SEPIA = mat3(
    0.393, 0.349, 0.272,   // column R: how R feeds R', G', B'
    0.769, 0.686, 0.534,   // column G
    0.189, 0.168, 0.131    // column B
);

void main() {
    vec3 c = source_at(v_pixel).rgb;
    frag_color = vec4(mix(c, clamp(SEPIA * c, 0.0, u_ceiling), u_amount), 1.0);
}
