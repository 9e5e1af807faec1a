#version 330 core
// Silhouette methods 3 and 4, edge and shell expansion: each vertex moved out along in_normal
// (a face normal for edge expansion, a vertex normal for the shell) by u_width pixels on screen:
// the normal is projected and the clip position offset in that direction, scaled by w so the
// outline is u_width pixels wide at any depth and any output size.
#include "lib/scene.glsl"

in vec3 in_position;
in vec3 in_normal;
uniform float u_width;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    // A zero normal (the shell's rows that stay in place) stays zero: normalize() of it is
    // undefined (NaN on llvmpipe, which only the comparison below happened to turn away).
    vec3 m = u_normal_matrix * in_normal;
    vec3 n = dot(m, m) > 0.0 ? normalize(m) : vec3(0.0);
    vec4 clip = u_proj * u_view * world;
    vec4 clip_n = u_proj * u_view * vec4(n, 0.0);
    vec2 dir = clip_n.xy * u_resolution;  // in pixels (up to a common factor)
    float len = length(dir);
    if (len > 1e-9) clip.xy += (dir / len) * (2.0 * u_width / u_resolution) * clip.w;
    gl_Position = clip;
}
