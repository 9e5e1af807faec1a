#version 330 core
// Real-time hatching with a tonal art map (server/techniques/materials/hatching.py and
// hatching_tam.py): Praun et al. 2001 (the two nearest tones blended) or Webb et al. 2002 (a
// threshold image compared per pixel). Texture coordinates: object-space planar projection
// (the plane the normal faces most, or the three blended: PROJECTION_BLEND), so the strokes
// stay on the surface as it moves (see shaders/README.md); or, with PROJECTION_UV, the mesh's
// own UVs where it has them (v_uv.z is 1), the dominant plane where it has none.
#include "lib/scene.glsl"

in vec3 v_world_pos;
in vec3 v_normal;
in float v_view_depth;
in vec3 v_object_pos;
in vec3 v_object_normal;
in vec3 v_uv;
flat in int v_material;
#include "gbuffer/output.glsl"  // write_gbuffer(): the G-buffer as a second output

uniform int u_mode;             // 0 Praun: blend the two nearest tones, 1 Webb: threshold
uniform int u_tones;            // 1..8 tone images; tone 0 is paper
uniform int u_bands;            // 0: the tone as it is; N: cut into N bands (a cel ramp)
uniform float u_scale;          // tiles per object-space unit
uniform float u_texels;         // the TAM's level 0 size in texels
// Defined (by the technique) to blend the three planes; otherwise the dominant plane only.
// #define PROJECTION_BLEND
// Defined to take the mesh's UVs (x u_scale) where it has them.
// #define PROJECTION_UV
uniform float u_sharpness;      // triplanar weights |n|^sharpness
uniform vec3 u_ink;
uniform vec3 u_paper;
uniform sampler2DArray u_tam;   // layer j: tones 3j+1..3j+4 in r, g, b, a; own mip levels
                                // (strokes keep their width in texels)
uniform sampler2D u_threshold;  // r * 255 / 127: darkness at which the texel is first inked
                                // (2.0: never)

layout(location = 0) out vec4 frag_color;  // the G-buffer, where written, is location 1

// Darkness in 0..1: 1 - max(0, n·l) of the key light, per fragment; with bands, the tone is
// first cut into u_bands bands and taken at the band's centre.
float darkness() {
    if (u_light_count == 0) return 1.0;
    float t = clamp(dot(normalize(v_normal), u_light_dir[0]), 0.0, 1.0);
    if (u_bands > 0) {
        float n = float(u_bands);
        t = (min(floor(t * n), n - 1.0) + 0.5) / n;
    }
    return 1.0 - t;
}

// GL's level of detail for a plane's coordinates: log2 of the larger of their derivatives'
// lengths, in level-0 texels.
float plane_lod(vec2 gx, vec2 gy) {
    return log2(max(max(length(gx), length(gy)) * u_texels, 1e-8));
}

// Every lookup takes its level of detail from plane_lod, GL's own formula (the larger
// derivative length, not an implementation's approximation of it, which the GL specification
// allows and renderers differ in: at grazing angles softpipe and llvmpipe pick other levels,
// and a thresholded TAM shows the level it reads). The derivatives are of the continuous
// object-space position, taken outside any branch, so a plane switch is no seam in them.
#define TAM_LOOKUP(s, p, lod) textureLod(s, p, lod)

// The ink of one projection at coordinates uv.
float ink_at(vec2 uv, float lod, float x) {
    if (u_mode == 1) {
        // Inked where the darkness reaches the texel's threshold: crisp strokes, and a texel
        // inked at one darkness is inked at every darker one (nesting holds per pixel).
        float thr = TAM_LOOKUP(u_threshold, uv, lod).r * (255.0 / 127.0);
        return step(thr, x);
    }
    float s = x * float(u_tones);
    int lo = min(int(floor(s)), u_tones);
    int hi = min(lo + 1, u_tones);
    // Both tones are in one layer (tone 0, paper, is no channel): one lookup.
    int layer = max(lo - 1, 0) / 3;
    vec4 t = TAM_LOOKUP(u_tam, vec3(uv, float(layer)), lod);
    ivec4 channel = ivec4(1, 2, 3, 4) + 3 * layer;  // the tones of r, g, b, a
    float a = dot(t, vec4(equal(ivec4(lo), channel)));
    float b = dot(t, vec4(equal(ivec4(hi), channel)));
    return mix(a, b, s - float(lo));
}

void main() {
    float x = darkness();
    vec3 p = v_object_pos * u_scale;
    float ink;
#ifndef PROJECTION_BLEND
    // The plane the object-space normal faces most: one lookup; the strokes turn where the
    // plane changes (a seam along which the normal is diagonal).
    vec3 px = dFdx(p), py = dFdy(p);
    vec3 an = abs(v_object_normal);
    bool on_x = an.x >= an.y && an.x >= an.z;
    vec2 uv = on_x ? p.yz : (an.y >= an.z ? p.zx : p.xy);
    float lod = on_x ? plane_lod(px.yz, py.yz)
                     : (an.y >= an.z ? plane_lod(px.zx, py.zx) : plane_lod(px.xy, py.xy));
#ifdef PROJECTION_UV
    // The mesh's UVs: their derivatives are taken here, outside the branch, like the planes'.
    vec2 t = v_uv.xy * u_scale;
    vec2 tx = dFdx(t), ty = dFdy(t);
    if (v_uv.z > 0.5) {
        uv = t;
        lod = plane_lod(tx, ty);
    }
#endif
    ink = ink_at(uv, lod, x);
#else
    // Triplanar: the three planes blended by |n|^sharpness; a plane whose weight is under
    // 1 % is skipped (its level of detail is explicit, so the branch is safe).
    vec3 px = dFdx(p), py = dFdy(p);  // outside the branches below
    vec3 w = pow(abs(normalize(v_object_normal)), vec3(u_sharpness));
    w /= max(w.x + w.y + w.z, 1e-6);
    ink = 0.0;
    if (w.x > 0.01) ink += w.x * ink_at(p.yz, plane_lod(px.yz, py.yz), x);
    if (w.y > 0.01) ink += w.y * ink_at(p.zx, plane_lod(px.zx, py.zx), x);
    if (w.z > 0.01) ink += w.z * ink_at(p.xy, plane_lod(px.xy, py.xy), x);
#endif
    vec3 color = mix(u_paper, u_ink, clamp(ink, 0.0, 1.0));
    frag_color = vec4(color * u_material_tint[clamp(v_material, 0, 7)], 1.0);
    write_gbuffer(v_normal, v_view_depth);
}
