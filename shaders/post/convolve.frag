#version 330 core
// General convolution with a user kernel K of SIZE x SIZE (odd, r = SIZE / 2), u_kernel
// row-major with row 0 the image's top row (server/techniques/post/convolution.py flips and
// normalises it as asked):
//     out(x, y) = bias + sum_{i,j} K[i][j] * in(x + j - r, y + i - r)     (y down)
// Pixel coordinates here have y up, so row i sits r - i texels above the pixel. Borders clamp
// to the edge texel (post/source.glsl). Alpha is 1.
#include "post/source.glsl"
#ifndef SIZE
#define SIZE 3
#endif
const int R = SIZE / 2;
in vec2 v_pixel;
uniform float u_kernel[SIZE * SIZE];
uniform float u_bias;
out vec4 frag_color;

void main() {
    vec3 sum = vec3(0.0);
    for (int i = 0; i < SIZE; ++i)
        for (int j = 0; j < SIZE; ++j)
            sum += u_kernel[i * SIZE + j] * source_at(v_pixel + vec2(float(j - R), float(R - i))).rgb;
    frag_color = vec4(sum + u_bias, 1.0);
}
