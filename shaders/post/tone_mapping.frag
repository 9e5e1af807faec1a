#version 330 core
// Tone mapping, HDR to 0..1, after the exposure x = c * 2^u_exposure (stops):
//   0 clamp:    min(x, 1), what an 8-bit target does;
//   1 reinhard: Reinhard et al. 2002, global operator with a white point, on luminance
//               L = dot(x, u_luminance) (Rec. 709: 0.2126, 0.7152, 0.0722),
//               L_d = L (1 + L / L_white^2) / (1 + L),  out = x * L_d / L;
//   2 aces:     the ACES filmic curve fitted by Narkowicz (2015), per channel,
//               f(x) = x (2.51 x + 0.03) / (x (2.43 x + 0.59) + 0.14).
// The result is clamped to 0..1.
#include "post/source.glsl"
#include "post/tone_mapping.glsl"
in vec2 v_pixel;
uniform int u_operator;
uniform float u_exposure;
uniform float u_white;
uniform vec3 u_luminance;
out vec4 frag_color;

void main() {
    frag_color = tone_mapping_effect(source_at(v_pixel), u_operator, u_exposure, u_white, u_luminance);
}
