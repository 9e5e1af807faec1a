#version 330 core
// Pass inspector: the G-buffer's linear depth (its A channel) as grey, stretched over the depth
// range the mesh occupies (u_depth_range, from the renderer) so that the shape reads clearly;
// near is black, far and the background white.
in vec2 v_uv;
uniform sampler2D u_gbuffer;
uniform vec2 u_depth_range;
out vec4 frag_color;

void main() {
    float d = texture(u_gbuffer, v_uv).a;
    float g = d >= 1.0 ? 1.0 : clamp((d - u_depth_range.x) / (u_depth_range.y - u_depth_range.x), 0.0, 1.0);
    frag_color = vec4(vec3(g), 1.0);
}
