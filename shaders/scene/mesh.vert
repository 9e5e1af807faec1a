#version 330 core
// The vertex shader shared by every material technique.
#include "lib/scene.glsl"

in vec3 in_position;
in vec3 in_normal;
in float in_material;
in vec3 in_uv;              // (u, v, 1) on a mesh with UVs; unbound: GL's default (0, 0, 0)

out vec3 v_world_pos;
out vec3 v_normal;          // world space, interpolated (renormalise per fragment)
out vec4 v_ndotl;           // n·l per vertex for lights 0..3 (the lecture's per-vertex lighting)
out float v_view_depth;     // distance along the view axis
flat out int v_material;
out vec3 v_object_pos;      // object space, for textures fixed to the surface (hatching)
out vec3 v_object_normal;   // object space, not normalised
out vec3 v_uv;              // the mesh's UVs and, in z, 1 where it has them (0: none)

void main() {
    vec4 world = u_model * vec4(in_position, 1.0);
    v_world_pos = world.xyz;
    v_normal = normalize(u_normal_matrix * in_normal);
    v_ndotl = vec4(0.0);
    for (int i = 0; i < MAX_LIGHTS; ++i) {
        if (i < u_light_count) v_ndotl[i] = dot(v_normal, u_light_dir[i]);
    }
    v_material = int(in_material + 0.5);
    v_object_pos = in_position;
    v_object_normal = in_normal;
    v_uv = in_uv;
    vec4 view = u_view * world;
    v_view_depth = -view.z;
    gl_Position = u_proj * view;
}
