#version 330 core
// Team Fortress 2 illustrative shading (Mitchell, Francke, Eng 2007), server/techniques/materials/tf2.py:
//   k_d [ a(n) + Σ_i c_i w((α n·l_i + β)^γ) ]
//     + Σ_i k_s c_i max( f_s (v·r_i)^k_spec , f_r k_r (v·r_i)^k_rim )
//     + (n·u) f_r k_r a(v)
// with f_r = (1 - n·v)^4, r_i = reflect(-l_i, n). Clamps: α n·l + β at 0 before ^γ (then to the
// ramp's 0..1), v·r_i at 0 before its powers, n·v to 0..1, n·u at 0.
#include "lib/scene.glsl"
#include "lib/ambient_cube.glsl"

in vec3 v_world_pos;
in vec3 v_normal;
in float v_view_depth;
flat in int v_material;
#include "gbuffer/output.glsl"  // write_gbuffer(): the G-buffer as a second output

uniform vec3 u_kd;
uniform float u_alpha;
uniform float u_beta;
uniform float u_gamma;
uniform vec3 u_ks;
uniform float u_fs;
uniform float u_kspec;
uniform float u_kr;
uniform float u_krim;
uniform vec3 u_up;                // unit
uniform bool u_ambient_term;
uniform bool u_diffuse_term;
uniform bool u_specular_term;
uniform bool u_rim_term;
uniform bool u_up_rim_term;
uniform int u_debug;              // 0 off, 1 ambient, 2 diffuse warp, 3 specular, 4 rim, 5 up rim
uniform sampler2D u_warp;         // w, (width x 1)
uniform float u_warp_width;
uniform bool u_warp_linear;       // LINEAR: x = 0 and 1 sit on the end texel centres

layout(location = 0) out vec4 frag_color;  // the G-buffer, where written, is location 1

// The diffuse warp w(x), x in 0..1 (see server/techniques/materials/ramps.py for the texel layout).
vec3 warp(float x) {
    x = clamp(x, 0.0, 1.0);
    float u = u_warp_linear ? (x * (u_warp_width - 1.0) + 0.5) / u_warp_width : x;
    return texture(u_warp, vec2(u, 0.5)).rgb;
}

void main() {
    vec3 n = normalize(v_normal);
    vec3 v = view_vector(v_world_pos);
    float f_r = pow(1.0 - clamp(dot(n, v), 0.0, 1.0), 4.0);

    vec3 diffuse = vec3(0.0);
    vec3 specular = vec3(0.0);  // Σ k_s c_i f_s (v·r_i)^k_spec
    vec3 rim = vec3(0.0);       // Σ k_s c_i f_r k_r (v·r_i)^k_rim
    vec3 view_terms = vec3(0.0); // Σ k_s c_i max(enabled of the two)
    for (int i = 0; i < MAX_LIGHTS; ++i) {
        if (i >= u_light_count) break;
        vec3 l = u_light_dir[i];
        vec3 c = u_light_color[i];
        float modified_lambert = pow(max(u_alpha * dot(n, l) + u_beta, 0.0), u_gamma);
        diffuse += c * warp(modified_lambert);
        float vr = max(dot(v, reflect(-l, n)), 0.0);
        float s = u_fs * pow(vr, u_kspec);
        float r = f_r * u_kr * pow(vr, u_krim);
        specular += u_ks * c * s;
        rim += u_ks * c * r;
        view_terms += u_ks * c * max(u_specular_term ? s : 0.0, u_rim_term ? r : 0.0);
    }
    vec3 ambient = u_kd * ambient_cube(n);
    vec3 diffuse_warp = u_kd * diffuse;
    vec3 up_rim = max(dot(n, u_up), 0.0) * f_r * u_kr * ambient_cube(v);

    vec3 color;
    if (u_debug == 1) color = ambient;
    else if (u_debug == 2) color = diffuse_warp;
    else if (u_debug == 3) color = specular;
    else if (u_debug == 4) color = rim;
    else if (u_debug == 5) color = up_rim;
    else {
        color = (u_ambient_term ? ambient : vec3(0.0))
              + (u_diffuse_term ? diffuse_warp : vec3(0.0))
              + view_terms
              + (u_up_rim_term ? up_rim : vec3(0.0));
    }
    frag_color = vec4(color * u_material_tint[clamp(v_material, 0, 7)], 1.0);
    write_gbuffer(v_normal, v_view_depth);
}
