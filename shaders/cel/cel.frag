#version 330 core
// Cel shading: single tone, two tone, three tone and the Lake 2000 ramp (server/techniques/materials/cel.py).
#include "lib/scene.glsl"

in vec3 v_world_pos;
in vec3 v_normal;
in float v_view_depth;
in vec4 v_ndotl;
flat in int v_material;
#include "gbuffer/output.glsl"  // write_gbuffer(): the G-buffer as a second output

uniform int u_mode;               // 0 single, 1 two tone, 2 three tone, 3 Lake ramp
uniform bool u_use_texture;       // 1D lookup instead of conditionals
uniform bool u_per_vertex;        // interpolated per-vertex n·l, else per fragment
uniform vec3 u_lit_color;
uniform vec3 u_shadow_color;
uniform vec3 u_highlight_color;
uniform float u_threshold;
uniform float u_highlight_threshold;
uniform sampler2D u_ramp;         // (width x 1), NEAREST
uniform float u_ramp_width;
uniform bool u_texel_centres;

layout(location = 0) out vec4 frag_color;  // the G-buffer, where written, is location 1

// Tone input in 0..1: max(0, n·l) of the key light.
float key_ndotl() {
    if (u_light_count == 0) return 0.0;
    float d = u_per_vertex ? v_ndotl.x : dot(normalize(v_normal), u_light_dir[0]);
    return clamp(d, 0.0, 1.0);
}

vec3 lookup(float t) {
    // Snap to the centre of the texel t falls in: sampling at a texel edge is what makes the
    // one-texel highlight vanish or smear (three.js #14558).
    float u = u_texel_centres ? (min(floor(t * u_ramp_width), u_ramp_width - 1.0) + 0.5) / u_ramp_width
                              : t;
    return texture(u_ramp, vec2(u, 0.5)).rgb;
}

void main() {
    float t = key_ndotl();
    vec3 color;
    if (u_mode == 0) {
        color = u_lit_color;
    } else if (u_use_texture) {
        color = lookup(t);
    } else if (u_mode == 2 && t >= u_highlight_threshold) {
        color = u_highlight_color;
    } else {
        color = t >= u_threshold ? u_lit_color : u_shadow_color;
    }
    frag_color = vec4(color * u_material_tint[clamp(v_material, 0, 7)], 1.0);
    write_gbuffer(v_normal, v_view_depth);
}
