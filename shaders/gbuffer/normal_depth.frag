#version 330 core
// G-buffer: view-space normal in RGB (n * 0.5 + 0.5) and linear depth in A, normalised between
// the camera's near and far planes: the layout the seed's image-space inking uses. The target is
// floating point, so A keeps full precision. Cleared to (0.5, 0.5, 1, 1): facing the camera, far.
#include "lib/scene.glsl"

in vec3 v_normal;
in float v_view_depth;

uniform float u_near;
uniform float u_far;

out vec4 out_normal_depth;

void main() {
    vec3 n = normalize(mat3(u_view) * normalize(v_normal));
    if (!gl_FrontFacing) n = -n;
    float depth = clamp((v_view_depth - u_near) / (u_far - u_near), 0.0, 1.0);
    out_normal_depth = vec4(n * 0.5 + 0.5, depth);
}
