#version 330 core
// Silhouette method 1, surface angle: ink where the surface turns away from the eye,
// |n·v| < u_threshold, per fragment. Elsewhere the layer stays transparent but keeps the depth,
// so a hidden surface never inks through a visible one. Its line width follows the curvature
// (wide on gently curved parts, none at all on large flat faces that are seen edge-on only at once).
#include "lib/scene.glsl"

in vec3 v_world_pos;
in vec3 v_normal;

uniform vec3 u_ink;
uniform float u_threshold;
out vec4 frag_color;

void main() {
    vec3 n = normalize(v_normal);
    vec3 v = view_vector(v_world_pos);
    frag_color = abs(dot(n, v)) < u_threshold ? vec4(u_ink, 1.0) : vec4(0.0);
}
