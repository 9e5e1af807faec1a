#version 330 core
// The 2D shockwave of the post-processing tutorial the lecture cites (geeks3d, 2009): a ring of
// refraction expanding from a centre c. In normalised image coordinates uv (0..1, origin
// bottom-left as GL's texture coordinates; with u_round the x distance is scaled by the
// aspect ratio, so the ring is a circle on a non-square image), for d = |uv - c| and the
// ring's radius t = u_speed * (u_time - u_start), repeating every u_period seconds (0: once;
// before u_start there is no ring):
//     delta = d - t;  where |delta| <= w:  s = 1 - |a * delta|^b,  uv' = uv + dir * delta * s
// with dir = (uv - c) / d, and uv' = uv elsewhere; the output is the input at uv' (clamped to
// the edge, as every addressing mode of post/source.glsl reads). (a, b, w) = u_shape: the
// ring profile's scale and exponent and the ring's half width, the tutorial's (10, 0.8, 0.1).
#include "post/source.glsl"
in vec2 v_pixel;
uniform vec2 u_resolution;
uniform vec2 u_center;   // c, origin bottom-left
uniform vec3 u_shape;    // a, b, w
uniform float u_time;
uniform float u_speed;   // uv units per second
uniform float u_start;   // seconds
uniform float u_period;  // seconds, 0: once
uniform bool u_round;
out vec4 frag_color;

float ring_radius() {
    float elapsed = u_time - u_start;
    if (elapsed < 0.0) return -1.0 - u_shape.z;  // not started: no pixel is in the ring
    if (u_period > 0.0) elapsed = mod(elapsed, u_period);
    return u_speed * elapsed;
}

void main() {
    vec2 uv = v_pixel / u_resolution;
    vec2 scale = u_round ? vec2(u_resolution.x / u_resolution.y, 1.0) : vec2(1.0);
    vec2 offset = (uv - u_center) * scale;
    float d = length(offset);
    float delta = d - ring_radius();
    // d = 0 has no direction; it is inside the ring only while t <= w, and then moves nothing.
    if (abs(delta) <= u_shape.z && d > 1e-6) {
        float s = 1.0 - pow(abs(u_shape.x * delta), u_shape.y);
        uv += (offset / d) / scale * delta * s;
    }
    frag_color = source_at(uv * u_resolution);
}
