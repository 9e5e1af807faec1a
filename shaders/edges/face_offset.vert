#version 330 core
// Silhouette method 3, edge expansion: each vertex moved out along in_normal (its face's normal)
// in 3D, by u_width pixels' worth of world units at the vertex's depth, so the expanded surface
// is a true offset of the mesh: where a face is seen edge-on (at the silhouette) it moves
// u_width pixels on screen; a face that looks at the eye moves toward it, one that looks away
// moves away, so the expanded back faces stay behind the surface everywhere but beyond the
// silhouette. (A move in screen x/y alone would leave every expanded face at the surface's own
// depth, where any that fold over fight the surface for the pixel.)
#include "lib/scene.glsl"

in vec3 in_position;
in vec3 in_normal;
uniform float u_width;

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    vec3 n = u_normal_matrix * in_normal;  // unit, or zero for a corner that stays in place
    // World units per output pixel at this depth: 2 w / (P[1][1] H), w = 1 for orthographic.
    float w = (u_proj * u_view * world).w;
    float pixel = 2.0 * w / (u_proj[1][1] * u_resolution.y);
    world.xyz += n * (u_width * pixel);
    gl_Position = u_proj * u_view * world;
}
