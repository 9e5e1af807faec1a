#version 330 core
// Silhouette method 2, back-face biasing: the mesh moved toward the eye by u_bias world units
// (the constant delta); the slope-scaled form is glPolygonOffset, set by the pass.
#include "lib/scene.glsl"

in vec3 in_position;
uniform float u_bias;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    world.xyz += view_vector(world.xyz) * u_bias;
    gl_Position = u_proj * u_view * world;
}
