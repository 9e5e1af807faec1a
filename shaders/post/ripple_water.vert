#version 330 core
// screen_quad.vert plus the view ray of each corner (post/water.glsl): the homogeneous world
// points on the near and far planes, which interpolate linearly in screen space.
in vec2 in_position;
in vec2 in_texcoord;
uniform mat4 u_screen_proj;
uniform mat4 u_view;
uniform mat4 u_proj;
out vec2 v_pixel;
out vec4 v_near_h;
out vec4 v_far_h;

void main() {
    v_pixel = in_texcoord;
    gl_Position = u_screen_proj * vec4(in_position, 0.0, 1.0);
    mat4 unproject = inverse(u_proj * u_view);
    v_near_h = unproject * vec4(gl_Position.xy, -1.0, 1.0);
    v_far_h = unproject * vec4(gl_Position.xy, 1.0, 1.0);
}
