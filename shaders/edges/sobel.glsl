#version 330 core
// The Sobel filter on the G-buffer (normal in RGB as n * 0.5 + 0.5, linear depth in A), as
// one function: what sobel_horizontal.frag then sobel_edges.frag's mask compute in two steps,
// computed here at one pixel, in the same order of operations (the kernels factor as
// Gx = [1 2 1]^T [-1 0 1] and Gy = [-1 0 1]^T [1 2 1]; rows counted upward, GL's order; borders
// clamp), so the mask is the same bit for bit. The composite calls it where nobody asks for
// the steps as targets: one full-screen pass instead of three (bench/README.md).
// Returns the gradient magnitude of the normal (over its three encoded channels,
// sqrt(|Gx.rgb|² + |Gy.rgb|²)) in R, of the depth in view-space units (A times far - near) in G,
// and the edge mask (1 where either is over its threshold) in B.

vec4 sobel_texel(sampler2D g, ivec2 p) {
    ivec2 size = textureSize(g, 0);
    return texelFetch(g, clamp(p, ivec2(0), size - 1), 0);
}

// The horizontal step at row q: the derivative [-1 0 1] and the smoothing [1 2 1] across.
void sobel_across(sampler2D g, ivec2 q, out vec4 derivative, out vec4 smoothed) {
    vec4 l = sobel_texel(g, q - ivec2(1, 0));
    vec4 c = sobel_texel(g, q);
    vec4 r = sobel_texel(g, q + ivec2(1, 0));
    derivative = r - l;
    smoothed = l + 2.0 * c + r;
}

vec4 sobel_edges(sampler2D g, ivec2 p, float near, float far, float normal_threshold,
                 float depth_threshold, bool use_normal, bool use_depth) {
    ivec2 size = textureSize(g, 0);
    ivec2 up = ivec2(0, 1);
    // The rows the vertical step reads, clamped as it clamps them.
    ivec2 below = clamp(p - up, ivec2(0), size - 1);
    ivec2 here = clamp(p, ivec2(0), size - 1);
    ivec2 above = clamp(p + up, ivec2(0), size - 1);
    vec4 d_below, s_below, d_here, s_here, d_above, s_above;
    sobel_across(g, below, d_below, s_below);
    sobel_across(g, here, d_here, s_here);
    sobel_across(g, above, d_above, s_above);
    vec4 gx = d_below + 2.0 * d_here + d_above;
    vec4 gy = s_above - s_below;
    float normal_mag = sqrt(dot(gx.rgb, gx.rgb) + dot(gy.rgb, gy.rgb));
    float depth_mag = length(vec2(gx.a, gy.a)) * (far - near);
    bool edge = (use_normal && normal_mag > normal_threshold)
             || (use_depth && depth_mag > depth_threshold);
    return vec4(normal_mag, depth_mag, edge ? 1.0 : 0.0, 1.0);
}
