#version 330 core
// Heat ripple, pass 2: the water surface into a second texture holding a perturbation vector
// instead of a colour, (0, 0) wherever there is no water (the clear value). RG: the offset in
// pixels at which pass 3 samples the scene; B: 1 where the water is seen (its mask); A: the
// water's linear depth (G-buffer units). Water behind scene geometry (G-buffer depth nearer)
// is hidden: the depth test, done by hand against the G-buffer.
// The perturbation: two travelling sine waves over the surface at the hit point's world xz
// (post/ripple_wave.glsl).
#include "post/water.glsl"
#include "post/ripple_wave.glsl"
in vec2 v_pixel;
in vec4 v_near_h;
in vec4 v_far_h;
uniform sampler2D u_gbuffer;
uniform float u_time;
uniform float u_speed;
uniform float u_amplitude;
uniform float u_wavelength;
out vec4 frag_color;

void main() {
    vec3 hit;
    float depth;
    float scene_depth = texelFetch(u_gbuffer, ivec2(v_pixel), 0).a;
    if (!water_hit(v_near_h, v_far_h, hit, depth) || scene_depth < depth) {
        frag_color = vec4(0.0);
        return;
    }
    vec2 offset = ripple_offset(hit.xz, u_wavelength, u_amplitude, u_speed, u_time);
    frag_color = vec4(offset, 1.0, depth);
}
