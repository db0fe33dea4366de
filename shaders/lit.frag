#version 330 core
// Key + fill + hemisphere ambient; base colour = factor x texture x vertex colour.

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
in float v_heat;

uniform vec4 u_base_color;
uniform bool u_textured;
uniform sampler2D u_texture;
uniform vec3 u_eye;
uniform vec3 u_key_dir;      // towards the light, world space
uniform vec3 u_fill_dir;
uniform vec3 u_sky;
uniform vec3 u_ground;
uniform bool u_heat_map;     // colour by the selected joint's skin weight instead

// blue (0) -> cyan -> green -> yellow -> red (1)
vec3 heat(float w) {
    w = clamp(w, 0.0, 1.0);
    return clamp(vec3(1.5 - abs(4.0 * w - 3.0), 1.5 - abs(4.0 * w - 2.0), 1.5 - abs(4.0 * w - 1.0)),
                 0.0, 1.0);
}

out vec4 frag_color;

// Gamma 2 (square / square root) stands in for sRGB's 2.2: close, and far cheaper
// than pow() per pixel on a software rasteriser.
vec3 to_linear(vec3 c) { return c * c; }

void main() {
    vec4 base = u_base_color * v_color;
    if (u_heat_map) {
        vec3 h = heat(v_heat);
        base = vec4(h * h, 1.0);  // to linear, like a texture
    } else if (u_textured) {
        vec4 t = texture(u_texture, v_uv);
        base *= vec4(to_linear(t.rgb), t.a);
    }
    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_world);
    if (dot(n, v) < 0.0) n = -n;  // back faces of open or double-sided meshes
    float key = max(dot(n, u_key_dir), 0.0);
    float fill = max(dot(n, u_fill_dir), 0.0);
    vec3 ambient = mix(u_ground, u_sky, 0.5 + 0.5 * n.y);
    vec3 h = normalize(u_key_dir + v);
    float s = max(dot(n, h), 0.0);
    s *= s; s *= s; s *= s; s *= s; s *= s;  // s^32
    float spec = s * 0.25;
    vec3 light = ambient + key * vec3(1.0, 0.96, 0.9) * 0.75 + fill * vec3(0.55, 0.65, 0.85) * 0.3;
    vec3 color = base.rgb * light + spec * key;
    frag_color = vec4(sqrt(max(color, vec3(0.0))), base.a);
}
