#version 330 core
// Stencil-selected effects, the ripple: drawn only where the stencil equals this area's value,
// it samples the image at the perturbed pixel + offset, the heat ripple's two travelling sine
// waves (post/ripple_wave.glsl) over pixel coordinates, wavelength in pixels.
// The lecture's artefact has a stencil form too: a perturbed sample near the area's edge lands
// outside it (an object beside the water). u_area_aware is the fix: the mask target's alpha
// holds each pixel's stencil value (post/stencil_mark.frag), and a sample whose value is not
// this area's is not taken: the unperturbed pixel is used instead.
#include "post/source.glsl"
#include "post/ripple_wave.glsl"
in vec2 v_pixel;
uniform sampler2D u_mask;
uniform float u_value;
uniform float u_time;
uniform float u_speed;
uniform float u_amplitude;
uniform float u_wavelength;
uniform bool u_area_aware;
out vec4 frag_color;

void main() {
    vec2 coord = v_pixel + ripple_offset(v_pixel, u_wavelength, u_amplitude, u_speed, u_time);
    if (u_area_aware) {
        ivec2 last = textureSize(u_mask, 0) - 1;
        float value = texelFetch(u_mask, clamp(ivec2(floor(coord)), ivec2(0), last), 0).a;
        if (abs(value * 255.0 - u_value) > 0.5) coord = v_pixel;
    }
    frag_color = source_at(coord);
}
