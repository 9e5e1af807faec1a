#version 330 core
// Bloom, the bright pass: what exceeds the threshold, hue kept,
//     L = dot(c, u_luminance) (Rec. 709),  b = c * max(L - threshold, 0) / L
// (0 where L <= threshold). Written to a float target: b may be far above 1.
#include "post/source.glsl"
in vec2 v_pixel;
uniform float u_threshold;
uniform vec3 u_luminance;
out vec4 frag_color;

void main() {
    vec3 c = max(source_at(v_pixel).rgb, 0.0);
    float l = dot(c, u_luminance);
    frag_color = vec4(l > u_threshold ? c * ((l - u_threshold) / l) : vec3(0.0), 1.0);
}
