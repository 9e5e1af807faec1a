#version 330 core
// An ink layer over the image: premultiplied source-over. A layer is cleared to transparent
// black and drawn opaque, so after the MSAA resolve its colour is already multiplied by its
// coverage (alpha): out = layer.rgb + (1 - layer.a) * image.rgb.
in vec2 v_uv;
uniform sampler2D u_image;
uniform sampler2D u_layer;
out vec4 frag_color;

void main() {
    vec4 image = texture(u_image, v_uv);
    vec4 layer = texture(u_layer, v_uv);
    frag_color = vec4(layer.rgb + (1.0 - layer.a) * image.rgb, 1.0);
}
