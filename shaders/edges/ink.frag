#version 330 core
// Opaque ink for geometric outlines (back faces, shells, expanded faces).
uniform vec3 u_ink;
out vec4 frag_color;

void main() {
    frag_color = vec4(u_ink, 1.0);
}
