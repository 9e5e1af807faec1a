#version 330 core
// Black & white: colour-space conversion to luma, Y = dot(rgb, u_luma), written to all three
// channels. u_luma is Rec. 601 (0.299, 0.587, 0.114), the NTSC/JPEG weights and the default,
// or Rec. 709 (0.2126, 0.7152, 0.0722), the sRGB/HDTV primaries. The weights apply to the
// stored (gamma-encoded) values: luma, not linear luminance. u_amount mixes from the input.
#include "post/source.glsl"
#include "post/grayscale.glsl"
in vec2 v_pixel;
uniform vec3 u_luma;
uniform float u_amount;
out vec4 frag_color;

void main() {
    frag_color = grayscale_effect(source_at(v_pixel), u_luma, u_amount);
}
