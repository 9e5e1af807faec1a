#version 330 core
// Contrast enhancement as a function of one pixel (post/contrast.frag draws it alone,
// post/fused.frag chains it with the other per-pixel effects):
//     c' = clamp((c - pivot) * contrast + pivot + brightness, 0, ceiling)
vec4 contrast_effect(vec4 c, float contrast, float pivot, float brightness, float ceiling) {
    return vec4(clamp((c.rgb - pivot) * contrast + pivot + brightness, 0.0, ceiling), 1.0);
}
