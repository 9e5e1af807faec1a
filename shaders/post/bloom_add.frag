#version 330 core
// Bloom, the add: out = c + intensity * blur(bright pass) (u_bloom, same size, read by pixel).
#include "post/source.glsl"
in vec2 v_pixel;
uniform sampler2D u_bloom;
uniform float u_intensity;
out vec4 frag_color;

void main() {
    vec3 c = source_at(v_pixel).rgb;
    vec3 b = texelFetch(u_bloom, ivec2(v_pixel), 0).rgb;
    frag_color = vec4(c + u_intensity * b, 1.0);
}
