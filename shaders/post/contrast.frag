#version 330 core
// Contrast enhancement, a linear curve about a pivot, per channel:
//     c' = clamp((c - pivot) * contrast + pivot + brightness, 0, ceiling)
// ceiling (u_ceiling) is 1 on an 8-bit frame; on an HDR frame it is unbounded, so values over 1
// survive until a tone mapper maps them.
// contrast > 1 stretches values away from the pivot (0.5, mid grey, by default) and clips at
// the ends, < 1 flattens toward it; brightness shifts the result.
#include "post/source.glsl"
#include "post/contrast.glsl"
in vec2 v_pixel;
uniform float u_contrast;
uniform float u_pivot;
uniform float u_brightness;
uniform float u_ceiling;
out vec4 frag_color;

void main() {
    frag_color = contrast_effect(source_at(v_pixel), u_contrast, u_pivot, u_brightness, u_ceiling);
}
