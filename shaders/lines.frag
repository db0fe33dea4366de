#version 330 core
in vec4 v_color;
in vec3 v_world;
uniform vec3 u_fade_center;
uniform float u_fade_radius;  // 0: no fade (skeleton); >0: the grid fades out with distance
out vec4 frag_color;
void main() {
    float a = v_color.a;
    if (u_fade_radius > 0.0) {
        float d = length(v_world.xz - u_fade_center.xz) / u_fade_radius;
        a *= clamp(1.0 - d * d, 0.0, 1.0);
    }
    frag_color = vec4(v_color.rgb, a);
}
