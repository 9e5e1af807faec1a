#version 330 core
// Tone mapping as a function of one pixel (post/tone_mapping.frag alone, post/fused.frag in a
// chain): operator 0 clamp, 1 Reinhard 2002 on luminance with a white point, 2 ACES (Narkowicz).
vec4 tone_mapping_effect(vec4 c, int op, float exposure, float white, vec3 luminance) {
    vec3 x = max(c.rgb, 0.0) * exp2(exposure);
    vec3 y;
    if (op == 1) {
        float l = dot(x, luminance);
        float ld = l * (1.0 + l / (white * white)) / (1.0 + l);
        y = l > 0.0 ? x * (ld / l) : vec3(0.0);
    } else if (op == 2) {
        y = x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14);
    } else {
        y = x;
    }
    return vec4(clamp(y, 0.0, 1.0), 1.0);
}
