#version 330 core
// Gooch warm-to-cool shading (server/techniques/materials/gooch.py): t = (1 + n·l)/2 of the key light,
// per vertex (the lecture) or per fragment, looked up per fragment in a 1D gradient whose t = 0
// end is k_cool and t = 1 end is k_warm (warm toward the light). Optional Phong highlight.
#include "lib/scene.glsl"

in vec3 v_world_pos;
in vec3 v_normal;
in float v_view_depth;
in vec4 v_ndotl;
flat in int v_material;
#include "gbuffer/output.glsl"  // write_gbuffer(): the G-buffer as a second output

uniform bool u_per_vertex;
uniform sampler2D u_gradient;     // (width x 1): cool at t = 0, warm at t = 1
uniform float u_gradient_width;
uniform bool u_gradient_linear;   // LINEAR: t = 0 and 1 sit on the end texel centres
uniform bool u_highlight;
uniform float u_highlight_exponent;
uniform float u_highlight_strength;

layout(location = 0) out vec4 frag_color;  // the G-buffer, where written, is location 1

void main() {
    vec3 n = normalize(v_normal);
    vec3 l = u_light_dir[0];
    // With no light n·l = 0: the middle of the gradient.
    float ndotl = u_light_count == 0 ? 0.0 : (u_per_vertex ? v_ndotl.x : dot(n, l));
    float t = clamp(0.5 * (1.0 + ndotl), 0.0, 1.0);
    float u = u_gradient_linear ? (t * (u_gradient_width - 1.0) + 0.5) / u_gradient_width : t;
    vec3 color = texture(u_gradient, vec2(u, 0.5)).rgb;
    if (u_highlight && u_light_count > 0) {
        vec3 v = view_vector(v_world_pos);
        float rv = max(dot(reflect(-l, n), v), 0.0);
        color += u_highlight_strength * u_light_color[0] * pow(rv, u_highlight_exponent);
    }
    frag_color = vec4(color * u_material_tint[clamp(v_material, 0, 7)], 1.0);
    write_gbuffer(v_normal, v_view_depth);
}
