#version 330 core
// The heat ripple's perturbation, shared by post/ripple_water.frag (over the water plane, p in
// world xz) and post/stencil_ripple.frag (over a stencil area, p in pixels): two travelling
// sine waves,
//     q = 2 pi p / wavelength,  ph = 2 pi speed time
//     offset = amplitude * (sin(q.x + 0.5 q.y + ph), cos(q.y - 0.3 q.x + 1.3 ph))
// The offset is in pixels: where the perturbed sample is taken.
vec2 ripple_offset(vec2 p, float wavelength, float amplitude, float speed, float time) {
    vec2 q = 6.28318531 * p / wavelength;
    float ph = 6.28318531 * speed * time;
    return amplitude * vec2(sin(q.x + 0.5 * q.y + ph), cos(q.y - 0.3 * q.x + 1.3 * ph));
}
