#version 330 core
// The taps of a blur kernel, shared by post/blur_taps.vert and post/blur.frag. Defines:
//   RADIUS r (the kernel is D = 2r + 1 texels wide), AXIS 0 horizontal, 1 vertical (the two
//   passes of the separable form), 2 both (the single-pass D x D form).
// Tap k (row-major, dy outer, dx inner) sits at tap_offset(k) texels with weight tap_weight(k):
// the 1D weights u_weights[D] (box: 1/D; Gaussian: exp(-x^2 / (2 sigma^2)), normalised to sum
// 1), and their product w[dx] * w[dy] for the single pass, so both forms compute the same sum.
// VARYING_TAPS: how many tap coordinates fit in varyings, two per vec4, keeping one vec4 for
// v_pixel: 2 * (gl_MaxVaryingComponents / 4 - 1), 62 for llvmpipe's 128 components.
#ifndef RADIUS
#define RADIUS 1
#endif
#ifndef AXIS
#define AXIS 0
#endif
const int D = 2 * RADIUS + 1;
#if AXIS == 2
const int TAPS = D * D;
#else
const int TAPS = D;
#endif
const int CAP_TAPS = 2 * (gl_MaxVaryingComponents / 4 - 1);
const int VARYING_TAPS = TAPS < CAP_TAPS ? TAPS : CAP_TAPS;

uniform float u_weights[D];

vec2 tap_offset(int k) {
#if AXIS == 0
    return vec2(float(k - RADIUS), 0.0);
#elif AXIS == 1
    return vec2(0.0, float(k - RADIUS));
#else
    return vec2(float(k % D - RADIUS), float(k / D - RADIUS));
#endif
}

float tap_weight(int k) {
#if AXIS == 2
    return u_weights[k % D] * u_weights[k / D];
#else
    return u_weights[k];
#endif
}
