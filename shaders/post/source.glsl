#version 330 core
// The input image of a post pass (u_image) at a pixel coordinate (origin bottom-left, pixel
// centres at +0.5), addressed one of three ways, chosen by the define ADDRESSING:
//   0  a real GL_TEXTURE_RECTANGLE through sampler2DRect: texture(u_image, pixel), coordinates
//      in [0,w]x[0,h], no mipmaps, clamp to edge (the lecture's texture rectangle);
//   1  a 2D texture read by texelFetch at the integer texel (clamped to the edge by hand);
//   2  a 2D texture read by texture() at normalised coordinates pixel / size (NEAREST, clamp).
// All three return the same texel for the same pixel (tests/test_post_addressing.py).
// SOURCE_OFFSET(pixel, dx, dy) reads the texel (dx, dy) away with textureOffset, offsets
// compile-time constants; for 1 and 2 it is textureOffset on the 2D texture at normalised
// coordinates (texelFetchOffset does not clamp at the border).
#ifndef ADDRESSING
#define ADDRESSING 1
#endif

#if ADDRESSING == 0
uniform sampler2DRect u_image;
vec2 source_size() { return vec2(textureSize(u_image)); }
vec4 source_at(vec2 pixel) { return texture(u_image, pixel); }
#define SOURCE_OFFSET(pixel, dx, dy) textureOffset(u_image, (pixel), ivec2(dx, dy))
#else
uniform sampler2D u_image;
vec2 source_size() { return vec2(textureSize(u_image, 0)); }
#if ADDRESSING == 1
vec4 source_at(vec2 pixel) {
    ivec2 last = textureSize(u_image, 0) - 1;
    return texelFetch(u_image, clamp(ivec2(floor(pixel)), ivec2(0), last), 0);
}
#else
vec4 source_at(vec2 pixel) { return texture(u_image, pixel / source_size()); }
#endif
#define SOURCE_OFFSET(pixel, dx, dy) textureOffset(u_image, (pixel) / source_size(), ivec2(dx, dy))
#endif
