#version 330 core
// Explicit edges widened to quads (core GL promises no line wider than 1 px). An edge is a
// silhouette when one adjacent face looks at the eye and the other away; otherwise it is drawn
// as the first of border, crease, material that it is (each can be switched off). Priority:
// silhouette > border > crease > material, so a cube edge that is both a crease and a
// silhouette takes the silhouette's colour. Widths are in pixels: a crease, border or material
// quad is centred on the edge; a silhouette quad lies outward, on the side the back face
// projects to, so that the front surface (nearer than the edge) never hides half of it.
// A small depth offset toward the eye (u_depth_offset, NDC) keeps the edge from z-fighting the
// faces it lies on while hidden edges stay hidden.
#include "lib/scene.glsl"

layout(lines) in;
layout(triangle_strip, max_vertices = 4) out;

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
    vec4 corners[2] = vec4[2](c0, c1);
    for (int i = 0; i < 2; ++i) {
        vec4 c = corners[i];
        for (int j = 0; j < 2; ++j) {
            float t = j == 0 ? lo : hi;
            vec2 offset = side * t * 2.0 / u_resolution * c.w;
            gl_Position = vec4(c.xy + offset, c.z - u_depth_offset * c.w, c.w);
            EmitVertex();
        }
    }
    EndPrimitive();
}
