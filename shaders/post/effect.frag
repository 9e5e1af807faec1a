#version 330 core
// A per-pixel effect alone, for an effect declared without a stage of its own
// (server/techniques/post/common.py, per_pixel_effect): its library is included at
// "#pragma libraries", and server/techniques/post/common.py writes the defines from the
// declaration:
//   EFFECT_UNIFORMS  the effect's arguments as uniforms, e.g. uniform float u_amount; ...
//   EFFECT_CALL      its function on the pixel, e.g. sepia_effect(source_at(v_pixel), u_amount)
#include "post/source.glsl"
#pragma libraries
in vec2 v_pixel;
EFFECT_UNIFORMS
out vec4 frag_color;

void main() {
    frag_color = EFFECT_CALL;
}
