#version 330 core
// The ambient cube (Source SDK form), TF2's directional ambient term a(d): six colours, one per
// axis direction, weighted by the squared components of the unit vector d. The weights sum to 1
// for a unit d, so a constant cube gives that constant.
uniform vec3 u_ambient_cube[6];   // +x, -x, +y, -y, +z, -z

vec3 ambient_cube(vec3 d) {
    vec3 w = d * d;
    return w.x * u_ambient_cube[d.x < 0.0 ? 1 : 0]
         + w.y * u_ambient_cube[d.y < 0.0 ? 3 : 2]
         + w.z * u_ambient_cube[d.z < 0.0 ? 5 : 4];
}
