#version 330 core
// Blur: the weighted sum of TAPS texels around the pixel (post/blur_taps.glsl gives the
// offsets and weights; box or Gaussian, separable or single pass). NEIGHBOURS picks how the
// neighbours' coordinates are found, three ways with identical pixels:
//   0  computed here in a loop: v_pixel + offset;
//   1  precomputed in the vertex shader into varyings (post/blur_taps.vert), as many as fit,
//      the rest computed as in 0;
//   2  textureOffset with compile-time offsets: TAP_LIST, from the pipeline, expands to one
//      TAP(k, dx, dy) per tap with literal offsets.
// Borders clamp to the edge texel (each addressing mode of post/source.glsl does).
#include "post/source.glsl"
#include "post/blur_taps.glsl"
#ifndef NEIGHBOURS
#define NEIGHBOURS 0
#endif
in vec2 v_pixel;
#if NEIGHBOURS == 1
in vec4 v_taps[(VARYING_TAPS + 1) / 2];
#endif
out vec4 frag_color;

void main() {
    vec4 sum = vec4(0.0);
#if NEIGHBOURS == 2
#define TAP(k, dx, dy) sum += tap_weight(k) * SOURCE_OFFSET(v_pixel, dx, dy);
    TAP_LIST
#else
    for (int k = 0; k < TAPS; ++k) {
        vec2 coord = v_pixel + tap_offset(k);
#if NEIGHBOURS == 1
        if (k < VARYING_TAPS) coord = k % 2 == 0 ? v_taps[k / 2].xy : v_taps[k / 2].zw;
#endif
        sum += tap_weight(k) * source_at(coord);
    }
#endif
    frag_color = sum;
}
