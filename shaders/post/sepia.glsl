#version 330 core
// Sepia as a function of one pixel (post/sepia.frag alone, post/fused.frag in a chain): the
// sepia matrix, clamped to 0..ceiling, mixed from the input by amount.
const mat3 SEPIA = mat3(
    0.393, 0.349, 0.272,   // column R: how R feeds R', G', B'
    0.769, 0.686, 0.534,   // column G
    0.189, 0.168, 0.131    // column B
);

vec4 sepia_effect(vec4 c, float amount, float ceiling) {
    return vec4(mix(c.rgb, clamp(SEPIA * c.rgb, 0.0, ceiling), amount), 1.0);
}
