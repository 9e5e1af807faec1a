#version 330 core
// X-toon (Barla, Thollot, Markosian 2006): a 2D tone map looked up at (tone, detail D)
// (server/techniques/materials/xtoon.py). tone = max(0, n·l) of the key light on x; D on y, D = 0 at the
// map's bottom row:
//   orientation  D = max(0, n·v)^s                          (rim light, backlight; the lecture)
//   depth        D = 1 - log(z / z_min) / log(z_max / z_min)  (levels of abstraction, aerial)
//   highlight    D = max(0, r·v)^s, r = reflect(-l, n)        (highlights)
// D is clamped to 0..1.
#include "lib/scene.glsl"

in vec3 v_world_pos;
in vec3 v_normal;
in vec4 v_ndotl;
in float v_view_depth;
flat in int v_material;
#include "gbuffer/output.glsl"  // write_gbuffer(): the G-buffer as a second output

uniform int u_detail_mode;        // 0 orientation, 1 depth, 2 highlight
uniform float u_detail_exponent;  // s
uniform float u_z_min;
uniform float u_z_max;
uniform bool u_per_vertex;        // tone from the interpolated per-vertex n·l
uniform sampler2D u_tonemap;      // x: tone 0..1, y: D 0..1

layout(location = 0) out vec4 frag_color;  // the G-buffer, where written, is location 1

// x^s for x in 0..1; GLSL leaves pow(0, 0) undefined, and s = 0 means "no falloff" (D = 1).
float falloff(float x, float s) {
    return s > 0.0 ? pow(max(x, 0.0), s) : 1.0;
}

void main() {
    vec3 n = normalize(v_normal);
    vec3 v = view_vector(v_world_pos);
    vec3 l = u_light_dir[0];
    float ndotl = u_light_count == 0 ? 0.0 : (u_per_vertex ? v_ndotl.x : dot(n, l));
    float tone = clamp(ndotl, 0.0, 1.0);

    float detail;
    if (u_detail_mode == 1) {
        // The paper's depth-based detail; z_min < z_max is checked by the parameter model.
        detail = 1.0 - log(v_view_depth / u_z_min) / log(u_z_max / u_z_min);
    } else if (u_detail_mode == 2) {
        detail = falloff(dot(reflect(-l, n), v), u_detail_exponent);
    } else {
        detail = falloff(dot(n, v), u_detail_exponent);
    }
    detail = clamp(detail, 0.0, 1.0);

    vec3 color = texture(u_tonemap, vec2(tone, detail)).rgb;
    frag_color = vec4(color * u_material_tint[clamp(v_material, 0, 7)], 1.0);
    write_gbuffer(v_normal, v_view_depth);
}
