#version 330 core
// The blurred coverage as a darkening of whatever is behind (blended), fading at the square's edge.
in vec2 v_uv;
uniform sampler2D u_mask;
uniform float u_strength;
out vec4 frag_color;

void main() {
    vec2 e = min(v_uv, 1.0 - v_uv);
    float fade = clamp(min(e.x, e.y) * 12.0, 0.0, 1.0);
    float a = texture(u_mask, v_uv).r * u_strength * fade;
    if (a < 0.004) discard;  // most of the square: no blending there
    frag_color = vec4(0.0, 0.0, 0.0, a);
}
