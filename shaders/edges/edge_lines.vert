#version 330 core
// Silhouette method 6, explicit edge detection: every mesh edge is a line whose two vertices
// carry both adjacent face normals (in_n1, in_n2) and the edge's classes from preprocessing
// (bits: 1 border, 2 crease, 4 material, 8 non-manifold). The geometry shader decides.
#include "lib/scene.glsl"

in vec3 in_position;
in vec3 in_n1;
in vec3 in_n2;
in float in_class;

out vec3 g_world;
out vec3 g_n1;
out vec3 g_n2;
out float g_class;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    g_world = world.xyz;
    g_n1 = normalize(u_normal_matrix * in_n1);
    g_n2 = normalize(u_normal_matrix * in_n2);
    g_class = in_class;
    gl_Position = u_proj * u_view * world;
}
