#version 330 core
// Black & white as a function of one pixel: Y = dot(rgb, luma) in all three channels, mixed
// from the input by amount (post/grayscale.frag alone, post/fused.frag in a chain).
vec4 grayscale_effect(vec4 c, vec3 luma, float amount) {
    float y = dot(c.rgb, luma);
    return vec4(mix(c.rgb, vec3(y), amount), 1.0);
}
