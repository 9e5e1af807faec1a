#version 330 core
// The Sobel filter's edge target (sobel.edges, for the inspector): R the normal's gradient
// magnitude, G the depth's in view-space units, B the mask (edges/sobel.glsl). The composite
// computes the same at each pixel itself unless this target is asked for.
#include "edges/sobel.glsl"
uniform sampler2D u_gbuffer;
uniform float u_near;
uniform float u_far;
uniform float u_normal_threshold;
uniform float u_depth_threshold;
uniform bool u_use_normal;
uniform bool u_use_depth;
out vec4 out_edges;

void main() {
    out_edges = sobel_edges(u_gbuffer, ivec2(gl_FragCoord.xy), u_near, u_far, u_normal_threshold,
                            u_depth_threshold, u_use_normal, u_use_depth);
}
