#version 330 core
// A 2D Gaussian (sigma ~ 1.2 texels) in 9 bilinear taps: each tap between texels averages four,
// so the 3 x 3 taps at +-1.2 texels cover a 5 x 5 footprint. The penumbra of the ground shadow
// (percentage-closer filtering of its coverage).
in vec2 v_uv;
uniform sampler2D u_source;
uniform vec2 u_texel;  // one texel, in uv
out vec4 frag_color;

void main() {
    float s = 0.0;
    for (int y = -1; y <= 1; ++y) {
        for (int x = -1; x <= 1; ++x) {
            float w = (x == 0 ? 2.0 : 1.0) * (y == 0 ? 2.0 : 1.0);  // 1-2-1 in each direction
            s += w * texture(u_source, v_uv + vec2(float(x), float(y)) * 1.2 * u_texel).r;
        }
    }
    frag_color = vec4(s / 16.0, 0.0, 0.0, 1.0);
}
