#version 330 core
// The Sobel edges over the scene: ink where the mask (B of the edge target) is set; with the
// filter switched off, the image unchanged.
uniform sampler2D u_image;
uniform sampler2D u_edges;
uniform vec3 u_ink;
uniform bool u_enabled;
out vec4 frag_color;

void main() {
    ivec2 p = ivec2(gl_FragCoord.xy);
    vec3 image = texelFetch(u_image, p, 0).rgb;
    float edge = u_enabled ? texelFetch(u_edges, p, 0).b : 0.0;
    frag_color = vec4(mix(image, u_ink, edge), 1.0);
}
