#version 330 core
// The water surface of the heat ripple: the plane y = u_water_level (world), a square of half
// size u_water_extent about the origin, found per pixel by intersecting the pixel's view ray.
// post/ripple_water.vert hands each fragment the ray as the homogeneous world points of the
// near and far planes (inverse(u_proj * u_view) of NDC z = -1 and 1; homogeneous points
// interpolate linearly across the screen, divided here per fragment).
uniform mat4 u_view;
uniform float u_near;
uniform float u_far;
uniform float u_water_level;
uniform float u_water_extent;

// The hit point in world space and its linear depth normalised like the G-buffer's A
// ((view depth - near) / (far - near)); false where the ray misses the water.
bool water_hit(vec4 near_h, vec4 far_h, out vec3 hit, out float depth) {
    vec3 a = near_h.xyz / near_h.w;
    vec3 b = far_h.xyz / far_h.w;
    float dy = b.y - a.y;
    if (abs(dy) < 1e-9) return false;
    float t = (u_water_level - a.y) / dy;
    if (t < 0.0 || t > 1.0) return false;
    hit = mix(a, b, t);
    if (max(abs(hit.x), abs(hit.z)) > u_water_extent) return false;
    float view_depth = -(u_view * vec4(hit, 1.0)).z;
    depth = (view_depth - u_near) / (u_far - u_near);
    return true;
}
