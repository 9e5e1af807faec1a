#version 330 core
// Explicit edges widened to quads (core GL promises no line wider than 1 px). An edge is a
// silhouette when one adjacent face looks at the eye and the other away; otherwise it is drawn
// as the first of border, crease, material that it is (each can be switched off). Priority:
// silhouette > border > crease > material, so a cube edge that is both a crease and a
// silhouette takes the silhouette's colour. Widths are in pixels: a crease, border or material
// quad is centred on the edge; a silhouette quad lies outward, on the side the back face
// projects to, so that the front surface (nearer than the edge) never hides half of it.
// A centred quad is two halves, each lying in the plane of the front face it covers (depth is
// affine over a plane in NDC): at the edge's own depth, the half over a face that rises toward
// the eye would be behind that face and lost to the depth test. A small depth offset toward
// the eye (u_depth_offset, NDC) keeps the edge from z-fighting the faces it lies on while
// hidden edges stay hidden.
#include "lib/scene.glsl"

layout(lines) in;
layout(triangle_strip, max_vertices = 6) out;

in vec3 g_world[];
in vec3 g_n1[];
in vec3 g_n2[];
in float g_class[];

uniform bool u_enabled[4];     // silhouette, border, crease, material
uniform vec3 u_colors[4];
uniform float u_widths[4];     // pixels
uniform float u_depth_offset;

flat out vec3 f_color;

const int SILHOUETTE = 0;
const int BORDER = 1;
const int CREASE = 2;
const int MATERIAL = 3;

// The NDC depth gradient over the screen of the plane through an edge (NDC delta ``run``
// along it) and a point off it (NDC delta ``off`` from a point on the edge); none (the edge's
// own depth across it) where the plane is seen edge-on.
vec2 plane_slope(vec3 run, vec3 off) {
    float det = run.x * off.y - run.y * off.x;
    if (abs(det) < 1e-3 * length(run.xy) * length(off.xy)) return vec2(0.0);
    return vec2(run.z * off.y - off.z * run.y, off.z * run.x - run.z * off.x) / det;
}

void main() {
    int bits = int(g_class[0] + 0.5);
    vec3 mid = 0.5 * (g_world[0] + g_world[1]);
    vec3 v = view_vector(mid);
    bool border = (bits & 1) != 0;
    bool facing1 = dot(g_n1[0], v) > 0.0;
    bool facing2 = dot(g_n2[0], v) > 0.0;
    int kind = -1;
    if (!border && facing1 != facing2 && u_enabled[SILHOUETTE]) kind = SILHOUETTE;
    else if (border && u_enabled[BORDER]) kind = BORDER;
    else if ((bits & 10) != 0 && u_enabled[CREASE]) kind = CREASE;  // crease or non-manifold
    else if ((bits & 4) != 0 && u_enabled[MATERIAL]) kind = MATERIAL;
    if (kind < 0) return;

    vec4 c0 = gl_in[0].gl_Position;
    vec4 c1 = gl_in[1].gl_Position;
    if (c0.w <= 0.0 || c1.w <= 0.0) return;  // behind the eye: not clipped here, just skipped
    vec2 s0 = c0.xy / c0.w * 0.5 * u_resolution;
    vec2 s1 = c1.xy / c1.w * 0.5 * u_resolution;
    vec2 along = s1 - s0;
    if (dot(along, along) < 1e-12) along = vec2(1.0, 0.0);
    vec2 side = normalize(vec2(-along.y, along.x));
    float width = u_widths[kind];
    float lo = -0.5 * width, hi = 0.5 * width;
    if (kind == SILHOUETTE) {
        // Outward: toward where the back face's normal points on screen.
        vec3 back = facing1 ? g_n2[0] : g_n1[0];
        vec4 bn = u_proj * u_view * vec4(back, 0.0);
        float s = dot(side, bn.xy * u_resolution) >= 0.0 ? 1.0 : -1.0;
        lo = 0.0;
        hi = s * width;
    }
    f_color = u_colors[kind];
    // Each half's depth gradient over the screen (NDC): the plane of the front face on that
    // side, or none (the edge's own depth across it) where no front face lies there.
    vec3 p0 = c0.xyz / c0.w, p1 = c1.xyz / c1.w;
    vec3 run = g_world[1] - g_world[0];  // the way the first face runs the edge
    vec2 slope_lo = vec2(0.0), slope_hi = vec2(0.0);
    for (int f = 0; f < (border ? 1 : 2); ++f) {
        if (kind == SILHOUETTE || !(f == 0 ? facing1 : facing2)) continue;
        // Into the face, within its plane (counter-clockwise faces: left of their run).
        vec3 inward = f == 0 ? cross(g_n1[0], run) : cross(run, g_n2[0]);
        vec4 q = u_proj * u_view * vec4(mid + 0.01 * inward, 1.0);
        if (q.w <= 0.0) continue;
        vec3 pq = q.xyz / q.w;
        vec4 m = u_proj * u_view * vec4(mid, 1.0);
        vec3 pm = m.xyz / m.w;
        vec2 g = plane_slope(p1 - p0, pq - pm);
        if (dot(side, (pq.xy - pm.xy) * u_resolution) >= 0.0) slope_hi = g; else slope_lo = g;
    }
    vec4 corners[2] = vec4[2](c0, c1);
    vec3 ndc[2] = vec3[2](p0, p1);
    float ts[3] = float[3](lo, 0.5 * (lo + hi), hi);
    for (int j = 0; j < 3; ++j) {
        for (int i = 0; i < 2; ++i) {
            float t = ts[j];
            vec2 offset = side * t * 2.0 / u_resolution;
            // A steep face's plane must not carry a corner out of the depth range the edge
            // itself is in (it would be clipped away).
            float z = ndc[i].z + dot(t < 0.0 ? slope_lo : slope_hi, offset);
            z = clamp(z, min(ndc[i].z, -1.0), max(ndc[i].z, 1.0)) - u_depth_offset;
            float w = corners[i].w;
            gl_Position = vec4((ndc[i].xy + offset) * w, z * w, w);
            EmitVertex();
        }
    }
    EndPrimitive();
}
