#version 330 core
// The Sobel edges over the scene: ink where the mask is set, the mask computed here from the
// G-buffer (edges/sobel.glsl): one full-screen pass. The steps stay targets of their own for the
// inspector (sobel.horizontal, sobel.edges), drawn only when asked for, with the same mask.
// With the filter switched off, the image unchanged.
#include "edges/sobel.glsl"
uniform sampler2D u_image;
uniform sampler2D u_gbuffer;
uniform vec3 u_ink;
uniform bool u_enabled;
uniform float u_near;
uniform float u_far;
uniform float u_normal_threshold;
uniform float u_depth_threshold;
uniform bool u_use_normal;
uniform bool u_use_depth;
out vec4 frag_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 image = texelFetch(u_image, p, 0).rgb;
    float edge = 0.0;
    if (u_enabled) {
        edge = sobel_edges(u_gbuffer, p, u_near, u_far, u_normal_threshold, u_depth_threshold,
                           u_use_normal, u_use_depth).b;
    }
    frag_color = vec4(mix(image, u_ink, edge), 1.0);
}
