#version 330 core
// G-buffer: view-space normal in RGB (n * 0.5 + 0.5) and linear depth in A, normalised between
// the camera's near and far planes: the layout the lecture's image-space inking uses. The target is
// floating point, so A keeps full precision. Cleared to (0.5, 0.5, 1, 1): facing the camera, far.
#include "gbuffer/normal_depth.glsl"

in vec3 v_normal;
in float v_view_depth;

out vec4 out_normal_depth;

void main() {
    out_normal_depth = gbuffer_texel(v_normal, v_view_depth);
}
