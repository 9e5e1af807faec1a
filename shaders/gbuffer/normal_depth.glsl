#version 330 core
// The G-buffer's texel: view-space normal in RGB (n * 0.5 + 0.5) and linear depth in A,
// normalised between the camera's near and far planes: the layout the lecture's image-space inking
// uses. Written by gbuffer/normal_depth.frag (a draw of its own) or, through gbuffer/output.glsl,
// by a material's scene pass as a second output; both from scene/mesh.vert's v_normal and
// v_view_depth, by this one function.
#include "lib/scene.glsl"

uniform float u_near;
uniform float u_far;

vec4 gbuffer_texel(vec3 world_normal, float view_depth) {
    vec3 n = normalize(mat3(u_view) * normalize(world_normal));
    if (!gl_FrontFacing) n = -n;
    float depth = clamp((view_depth - u_near) / (u_far - u_near), 0.0, 1.0);
    return vec4(n * 0.5 + 0.5, depth);
}
