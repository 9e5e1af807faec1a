#version 330 core
// The depth pre-pass of an ink layer: the mesh's own depth, so that ink drawn after it is hidden
// wherever the surface hides it (colour writes are off; the value is never seen).
out vec4 frag_color;

void main() {
    frag_color = vec4(0.0);
}
