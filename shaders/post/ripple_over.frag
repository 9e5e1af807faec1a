#version 330 core
// Heat ripple, pass 4: the water drawn over the result, where pass 2's mask is set:
//     out = mix(refracted, water_color, opacity)
#include "post/source.glsl"
in vec2 v_pixel;
uniform sampler2D u_water;
uniform vec3 u_water_color;
uniform float u_opacity;
out vec4 frag_color;

void main() {
    vec3 c = source_at(v_pixel).rgb;
    float mask = texelFetch(u_water, ivec2(v_pixel), 0).b;
    frag_color = vec4(mix(c, u_water_color, u_opacity * mask), 1.0);
}
