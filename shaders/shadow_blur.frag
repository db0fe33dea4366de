#version 330 core
// One direction of a separable Gaussian (sigma ~ 2.5 texel steps), 9 bilinear taps: the
// penumbra of the ground shadow (percentage-closer filtering of its coverage).
in vec2 v_uv;
uniform sampler2D u_source;
uniform vec2 u_step;  // one texel along the blur's direction, in uv
out vec4 frag_color;

void main() {
    const float w[5] = float[](0.2042, 0.1802, 0.1238, 0.0663, 0.0276);
    float s = texture(u_source, v_uv).r * w[0];
    for (int i = 1; i < 5; ++i) {
        s += (texture(u_source, v_uv + u_step * float(i)).r + texture(u_source, v_uv - u_step * float(i)).r) * w[i];
    }
    frag_color = vec4(s / 1.0, 0.0, 0.0, 1.0);
}
