#version 330 core
// The G-buffer as a second output of a material's scene pass. A material fragment stage includes
// this and ends its main() with write_gbuffer(v_normal, v_view_depth). Compiled with
// GBUFFER_OUTPUT defined (the frame graph does so for a single-sampled scene whose G-buffer the
// frame reads: server/render/lowering.py), it writes at location 1 what a draw of
// gbuffer/normal_depth.frag would write at this fragment, and the G-buffer needs no draw of its
// own; without it, it writes nothing. An edited material that leaves it out still works: the
// frame graph draws the G-buffer on its own when the scene's GLSL is edited.
#ifdef GBUFFER_OUTPUT
#include "gbuffer/normal_depth.glsl"

layout(location = 1) out vec4 out_normal_depth;
#endif

void write_gbuffer(vec3 world_normal, float view_depth) {
#ifdef GBUFFER_OUTPUT
    out_normal_depth = gbuffer_texel(world_normal, view_depth);
#endif
}
