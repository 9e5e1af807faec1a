#version 330 core
// Heat ripple, pass 3: the final image samples the scene (pass 1) at the perturbed coordinate
// pixel + offset (pass 2's RG). The lecture's artefact: an object out of the water, near the
// water in the image, is sampled into the ripples. The depth-aware fix (u_depth_aware): a
// sample whose G-buffer depth is nearer than this pixel's water surface lies in front of the
// water, not under it, and is not taken: the unperturbed pixel is used instead.
#include "post/source.glsl"
in vec2 v_pixel;
uniform sampler2D u_water;
uniform sampler2D u_gbuffer;
uniform bool u_depth_aware;
out vec4 frag_color;

void main() {
    ivec2 p = ivec2(v_pixel);
    vec4 water = texelFetch(u_water, p, 0);
    vec2 coord = v_pixel + water.rg;
    if (u_depth_aware && water.b > 0.5) {
        ivec2 last = textureSize(u_gbuffer, 0) - 1;
        float sample_depth = texelFetch(u_gbuffer, clamp(ivec2(floor(coord)), ivec2(0), last), 0).a;
        if (sample_depth < water.a) coord = v_pixel;
    }
    frag_color = source_at(coord);
}
