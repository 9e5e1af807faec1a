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
in vec2 v_pixel;
uniform int u_operator;
uniform float u_exposure;
uniform float u_white;
uniform vec3 u_luminance;
out vec4 frag_color;

void main() {
    vec3 x = max(source_at(v_pixel).rgb, 0.0) * exp2(u_exposure);
    vec3 y;
    if (u_operator == 1) {
        float l = dot(x, u_luminance);
        float ld = l * (1.0 + l / (u_white * u_white)) / (1.0 + l);
        y = l > 0.0 ? x * (ld / l) : vec3(0.0);
    } else if (u_operator == 2) {
        y = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
    } else {
        y = x;
    }
    frag_color = vec4(clamp(y, 0.0, 1.0), 1.0);
}
