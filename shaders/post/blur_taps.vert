#version 330 core
// Blur, neighbours precomputed in the vertex shader: screen_quad.vert plus the coordinates of
// the first VARYING_TAPS taps (as many as gl_MaxVaryingComponents allows, post/blur_taps.glsl),
// two per vec4 varying; the interpolator hands each fragment its neighbours' coordinates.
#include "post/blur_taps.glsl"
in vec2 in_position;
in vec2 in_texcoord;
uniform mat4 u_screen_proj;
out vec2 v_pixel;
out vec4 v_taps[(VARYING_TAPS + 1) / 2];

void main() {
    v_pixel = in_texcoord;
    for (int k = 0; k < VARYING_TAPS; k += 2) {
        vec2 a = in_texcoord + tap_offset(k);
        vec2 b = k + 1 < VARYING_TAPS ? in_texcoord + tap_offset(k + 1) : a;
        v_taps[k / 2] = vec4(a, b);
    }
    gl_Position = u_screen_proj * vec4(in_position, 0.0, 1.0);
}
