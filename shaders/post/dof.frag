#version 330 core
// Depth of field, pass 2: a gather over the disc of radius MAX_RADIUS. The sample at offset o
// joins the average when |o| <= min(r(pixel), r(sample)), r the circle of confusion's radius
// from pass 1 (u_coc's alpha, pixels): a sharp object does not bleed into the blurred
// background behind it, nor a blurred background onto a sharp object (a blurred foreground's
// edge stays hard over a sharp background: the price of the min). The centre always joins.
#include "post/source.glsl"
#ifndef MAX_RADIUS
#define MAX_RADIUS 6
#endif
in vec2 v_pixel;
uniform sampler2D u_coc;
out vec4 frag_color;

float coc_at(vec2 pixel) {
    ivec2 last = textureSize(u_coc, 0) - 1;
    return texelFetch(u_coc, clamp(ivec2(floor(pixel)), ivec2(0), last), 0).a;
}

void main() {
    float r = coc_at(v_pixel);
    vec3 sum = vec3(0.0);
    float count = 0.0;
    for (int dy = -MAX_RADIUS; dy <= MAX_RADIUS; ++dy)
        for (int dx = -MAX_RADIUS; dx <= MAX_RADIUS; ++dx) {
            vec2 o = vec2(float(dx), float(dy));
            float reach = min(r, coc_at(v_pixel + o));
            if (dot(o, o) <= reach * reach) {
                sum += source_at(v_pixel + o).rgb;
                count += 1.0;
            }
        }
    frag_color = vec4(sum / count, 1.0);
}
