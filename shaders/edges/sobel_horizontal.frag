#version 330 core
// Silhouette method 5, image processing: the separable Sobel filter's first (horizontal) pass
// over the G-buffer (normal in RGB as n * 0.5 + 0.5, linear depth in A). The 3x3 Sobel kernels
// factor as Gx = [1 2 1]^T [-1 0 1] and Gy = [-1 0 1]^T [1 2 1]: this pass writes the
// horizontal derivative [-1 0 1] (attachment 0) and the horizontal smoothing [1 2 1]
// (attachment 1) of all four channels; the vertical pass finishes both. Borders clamp.
uniform sampler2D u_gbuffer;
layout(location = 0) out vec4 out_derivative;
layout(location = 1) out vec4 out_smooth;

vec4 at(ivec2 p) {
    ivec2 size = textureSize(u_gbuffer, 0);
    return texelFetch(u_gbuffer, clamp(p, ivec2(0), size - 1), 0);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec4 l = at(p - ivec2(1, 0));
    vec4 c = at(p);
    vec4 r = at(p + ivec2(1, 0));
    out_derivative = r - l;
    out_smooth = l + 2.0 * c + r;
}
