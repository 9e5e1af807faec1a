#version 330 core
// The hatching's tonal art map for the inspector (target hatching.tam): tones 1..N from left to
// right, mip levels from level 0 (top) down, each image texel for texel (texelFetch) in its cell.
in vec2 v_uv;

uniform int u_mode;             // 0 blend: the tone images; 1 threshold: thresholded at each tone
uniform int u_tones;
uniform int u_levels;
uniform vec3 u_ink;
uniform vec3 u_paper;
uniform sampler2DArray u_tam;   // as in hatching.frag
uniform sampler2D u_threshold;

layout(location = 0) out vec4 frag_color;

void main() {
    vec2 cell = vec2(v_uv.x * float(u_tones), (1.0 - v_uv.y) * float(u_levels));
    int k = min(int(cell.x), u_tones - 1) + 1;
    int level = min(int(cell.y), u_levels - 1);
    vec2 f = fract(cell);
    f.y = 1.0 - f.y;  // each image upright
    float ink;
    if (u_mode == 1) {
        ivec2 size = textureSize(u_threshold, level);
        float thr = texelFetch(u_threshold, ivec2(f * vec2(size)), level).r * (255.0 / 127.0);
        // Half a stored step over the tone: the last strokes of a tone round either way.
        ink = step(thr, float(k) / float(u_tones) + 0.5 / 127.0);
    } else {
        int layer = (k - 1) / 3;
        ivec2 size = textureSize(u_tam, level).xy;
        vec4 t = texelFetch(u_tam, ivec3(ivec2(f * vec2(size)), layer), level);
        ink = dot(t, vec4(equal(ivec4(k), ivec4(1, 2, 3, 4) + 3 * layer)));
    }
    frag_color = vec4(mix(u_paper, u_ink, ink), 1.0);
}
