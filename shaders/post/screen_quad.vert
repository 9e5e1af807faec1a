#version 330 core
// The lecture's full-screen pass: two triangles covering [0,w]x[0,h] (a vertex buffer from the
// pipeline), positions and texture coordinates both in pixels, and the slide's projection
//     | 2/w  0    0  -1 |
//     | 0    2/h  0  -1 |
//     | 0    0   -1   0 |
//     | 0    0    0   1 |
// (glOrtho(0, w, 0, h, -1, 1)) mapping them to [-1,1]^2, built in Python as u_screen_proj.
// v_pixel reaches each fragment as its pixel centre (x + 0.5, y + 0.5), origin bottom-left:
// what texture(sampler2DRect, ...) takes, and texelFetch after floor.
in vec2 in_position;
in vec2 in_texcoord;
uniform mat4 u_screen_proj;
out vec2 v_pixel;

void main() {
    v_pixel = in_texcoord;
    gl_Position = u_screen_proj * vec4(in_position, 0.0, 1.0);
}
