#version 330 core
// The Sobel filter's vertical pass: Gx = [1 2 1]^T of the horizontal derivative, Gy = [-1 0 1]^T
// of the horizontal smoothing (rows counted upward, GL's order). Writes the gradient magnitude
// of the normal (over its three encoded channels, sqrt(|Gx.rgb|² + |Gy.rgb|²)) in R, of the
// depth in view-space units (A times far - near) in G, and the edge mask (1 where either is over
// its threshold) in B.
uniform sampler2D u_horizontal;    // attachment 0: horizontal derivative
uniform sampler2D u_horizontal_1;  // attachment 1: horizontal smoothing
uniform float u_near;
uniform float u_far;
uniform float u_normal_threshold;
uniform float u_depth_threshold;
uniform bool u_use_normal;
uniform bool u_use_depth;
out vec4 out_edges;

vec4 d(ivec2 p) {
    ivec2 size = textureSize(u_horizontal, 0);
    return texelFetch(u_horizontal, clamp(p, ivec2(0), size - 1), 0);
}

vec4 s(ivec2 p) {
    ivec2 size = textureSize(u_horizontal_1, 0);
    return texelFetch(u_horizontal_1, clamp(p, ivec2(0), size - 1), 0);
}

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    ivec2 up = ivec2(0, 1);
    vec4 gx = d(p - up) + 2.0 * d(p) + d(p + up);
    vec4 gy = s(p + up) - s(p - up);
    float normal_mag = sqrt(dot(gx.rgb, gx.rgb) + dot(gy.rgb, gy.rgb));
    float depth_mag = length(vec2(gx.a, gy.a)) * (u_far - u_near);
    bool edge = (u_use_normal && normal_mag > u_normal_threshold)
             || (u_use_depth && depth_mag > u_depth_threshold);
    out_edges = vec4(normal_mag, depth_mag, edge ? 1.0 : 0.0, 1.0);
}
