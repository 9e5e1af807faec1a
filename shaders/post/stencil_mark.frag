#version 330 core
// Stencil-selected effects, the marking pass: fragments survive only inside the area (the
// pipeline's stencil op writes the area's value wherever one does) and paint the area's
// colour, so the colour target is the stencil buffer shown as colours; its alpha holds the
// value itself, u_value / 255 (0 where unmarked: the clear), which an effect that samples
// away from its pixel reads to stay inside its area (post/stencil_ripple.frag). Areas, by the
// define SHAPE (a define, not a uniform: only the object and the water read the G-buffer, so
// a rectangle's or a disc's program has no sampler to bind and the frame no G-buffer pass):
//   0 a rectangle u_rect = (x0, y0, x1, y1) and 1 a disc u_circle = (cx, cy, r), in image
//     coordinates 0..1 with the origin top-left (r in units of the image height);
//   2 the object: wherever the G-buffer has geometry (depth < 1);
//   3 the water: the plane y = u_water_level seen in front of the scene (post/water.glsl).
#include "post/water.glsl"
in vec2 v_pixel;
in vec4 v_near_h;
in vec4 v_far_h;
uniform vec2 u_resolution;
#if SHAPE == 0
uniform vec4 u_rect;
#elif SHAPE == 1
uniform vec3 u_circle;
#else
uniform sampler2D u_gbuffer;
#endif
uniform vec3 u_mark_color;
uniform float u_value;
out vec4 frag_color;

bool inside() {
    vec2 uv = vec2(v_pixel.x / u_resolution.x, 1.0 - v_pixel.y / u_resolution.y);
#if SHAPE == 0
    return all(greaterThanEqual(uv, u_rect.xy)) && all(lessThan(uv, u_rect.zw));
#elif SHAPE == 1
    vec2 d = (uv - u_circle.xy) * vec2(u_resolution.x / u_resolution.y, 1.0);
    return length(d) < u_circle.z;
#else
    float scene_depth = texelFetch(u_gbuffer, ivec2(v_pixel), 0).a;
#if SHAPE == 2
    return scene_depth < 1.0;
#else
    vec3 hit;
    float depth;
    return water_hit(v_near_h, v_far_h, hit, depth) && depth <= scene_depth;
#endif
#endif
}

void main() {
    if (!inside()) discard;
    frag_color = vec4(u_mark_color, u_value / 255.0);
}
