#version 330 core
// The colour the geometry shader chose for this edge's class.
flat in vec3 f_color;
out vec4 frag_color;

void main() {
    frag_color = vec4(f_color, 1.0);
}
