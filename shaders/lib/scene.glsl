#version 330 core
// Uniforms every scene (mesh) pass gets from the pipeline; see shaders/README.md.
#ifndef MAX_LIGHTS
#define MAX_LIGHTS 4
#endif
uniform mat4 u_model;            // object to world
uniform mat4 u_view;             // world to view
uniform mat4 u_proj;             // view to clip
uniform mat3 u_normal_matrix;    // object to world, for normals
uniform vec3 u_eye;              // camera position, world space
uniform bool u_orthographic;     // true: v is the camera's forward axis, not eye - p
uniform vec3 u_view_dir;         // world-space direction the camera looks along
uniform int u_light_count;       // 0..MAX_LIGHTS
uniform vec3 u_light_dir[MAX_LIGHTS];   // unit, world space, from the surface toward the light
uniform vec3 u_light_color[MAX_LIGHTS];
uniform vec2 u_resolution;       // output size in pixels
uniform float u_time;            // seconds
uniform vec4 u_mouse;            // Shadertoy's iMouse: xy current, zw click (negated: released)
uniform int u_frame;             // Shadertoy's iFrame: frames painted by the page
uniform vec3 u_material_tint[8]; // per material id multiplier (white when the scene sets none)

// Unit vector from the surface toward the eye (v), for both camera types.
vec3 view_vector(vec3 world_pos) {
    return u_orthographic ? -u_view_dir : normalize(u_eye - world_pos);
}
