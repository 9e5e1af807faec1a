#version 330 core
// A copy of the input: the first pass of a chain that keeps the scene as its own target.
#include "post/source.glsl"
in vec2 v_pixel;
out vec4 frag_color;

void main() {
    frag_color = source_at(v_pixel);
}
