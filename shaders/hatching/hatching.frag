#version 330 core
// Real-time hatching with a tonal art map (server/techniques/hatching.py, hatching_tam.py):
// Praun et al. 2001 (the two nearest tones blended) or Webb et al. 2002 (a threshold image
// compared per pixel). Texture coordinates: object-space triplanar projection, so the strokes
// stay on the surface as it moves (see shaders/README.md).
#include "lib/scene.glsl"

in vec3 v_world_pos;
in vec3 v_normal;
in float v_view_depth;
in vec3 v_object_pos;
in vec3 v_object_normal;
flat in int v_material;
#include "gbuffer/output.glsl"  // write_gbuffer(): the G-buffer as a second output

uniform int u_mode;             // 0 Praun: blend the two nearest tones, 1 Webb: threshold
uniform int u_tones;            // 1..8 tone images; tone 0 is paper
uniform float u_scale;          // tiles per object-space unit
uniform float u_sharpness;      // triplanar weights |n|^sharpness
uniform vec3 u_ink;
uniform vec3 u_paper;
uniform sampler2D u_tam0;       // tones 1..4 in r, g, b, a; own mip levels (strokes keep width)
uniform sampler2D u_tam1;       // tones 5..8
uniform sampler2D u_threshold;  // r * 255 / 127: darkness at which the texel is first inked
                                // (2.0: never)

layout(location = 0) out vec4 frag_color;  // the G-buffer, where written, is location 1

// Darkness in 0..1: 1 - max(0, n·l) of the key light, per fragment.
float darkness() {
    if (u_light_count == 0) return 1.0;
    return 1.0 - clamp(dot(normalize(v_normal), u_light_dir[0]), 0.0, 1.0);
}

// The ink of one projection at coordinates uv (gradients given: sampled under a branch).
float ink_at(vec2 uv, vec2 gx, vec2 gy, float x) {
    if (u_mode == 1) {
        // Inked where the darkness reaches the texel's threshold: crisp strokes, and a texel
        // inked at one darkness is inked at every darker one (nesting holds per pixel).
        float thr = textureGrad(u_threshold, uv, gx, gy).r * (255.0 / 127.0);
        return step(thr, x);
    }
    float s = x * float(u_tones);
    int j = int(floor(s));
    float f = s - float(j);
    vec4 a = textureGrad(u_tam0, uv, gx, gy);
    vec4 b = u_tones > 4 ? textureGrad(u_tam1, uv, gx, gy) : vec4(1.0);
    float t[10] = float[10](0.0, a.r, a.g, a.b, a.a, b.r, b.g, b.b, b.a, 1.0);
    int lo = clamp(j, 0, u_tones);
    int hi = clamp(j + 1, 0, u_tones);
    return mix(t[lo], t[hi], f);
}

void main() {
    float x = darkness();
    vec3 p = v_object_pos * u_scale;
    vec3 px = dFdx(p), py = dFdy(p);
    vec3 w = pow(abs(normalize(v_object_normal)), vec3(u_sharpness));
    w /= max(w.x + w.y + w.z, 1e-6);
    float ink = 0.0;
    // Each plane's coordinates keep their orientation on the surface; a plane whose weight is
    // under 1 % is skipped (its gradients are explicit, so the branch is safe).
    if (w.x > 0.01) ink += w.x * ink_at(p.yz, px.yz, py.yz, x);
    if (w.y > 0.01) ink += w.y * ink_at(p.zx, px.zx, py.zx, x);
    if (w.z > 0.01) ink += w.z * ink_at(p.xy, px.xy, py.xy, x);
    vec3 color = mix(u_paper, u_ink, clamp(ink, 0.0, 1.0));
    frag_color = vec4(color * u_material_tint[clamp(v_material, 0, 7)], 1.0);
    write_gbuffer(v_normal, v_view_depth);
}
