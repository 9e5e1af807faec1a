#version 330 core
// Depth of field, pass 1: the circle of confusion by the thin-lens formula. A point at view
// depth S, through a lens of focal length f and aperture A focused at S1, images to a disc of
// diameter
//     c = A f / (S1 - f) * |S - S1| / S
// u_aperture is the lens constant A f / (S1 - f) in pixels (the disc of a point at infinity),
// so c = u_aperture * |S - S1| / S; the radius is min(c / 2, u_max_radius). S from the
// G-buffer's linear depth d (A channel): S = near + d (far - near).
// Out: rgb the radius / u_max_radius as grey (the inspector's view), a the radius in pixels.
in vec2 v_pixel;
uniform sampler2D u_gbuffer;
uniform float u_near;
uniform float u_far;
uniform float u_focus;
uniform float u_aperture;
uniform float u_max_radius;
out vec4 frag_color;

void main() {
    float d = texelFetch(u_gbuffer, ivec2(v_pixel), 0).a;
    float s = u_near + d * (u_far - u_near);
    float radius = min(0.5 * u_aperture * abs(s - u_focus) / s, u_max_radius);
    frag_color = vec4(vec3(radius / u_max_radius), radius);
}
