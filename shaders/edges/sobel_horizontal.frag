#version 330 core
// The Sobel filter's first step as a target of its own (sobel.horizontal, for the inspector):
// the horizontal derivative [-1 0 1] (attachment 0) and smoothing [1 2 1] (attachment 1) of
// the G-buffer's four channels (edges/sobel.glsl, the code the composite runs). Borders clamp.
#include "edges/sobel.glsl"
uniform sampler2D u_gbuffer;
layout(location = 0) out vec4 out_derivative;
layout(location = 1) out vec4 out_smooth;

void main() {
    sobel_across(u_gbuffer, ivec2(gl_FragCoord.xy), out_derivative, out_smooth);
}
