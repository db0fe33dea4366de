#version 330 core
// lit.frag for the crowd: the same key + fill + hemisphere ambient and texture, with fewer
// interpolated inputs (no heat map; vertex colour only where a primitive has one, CROWD_COLOR):
// a software rasteriser sets up every input of every triangle, and a crowd has many triangles.

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
#if defined(CROWD_COLOR)
in vec4 v_color;
#endif

uniform vec4 u_base_color;
uniform bool u_textured;
uniform sampler2D u_texture;
uniform vec3 u_eye;
uniform vec3 u_key_dir;      // towards the light, world space
uniform vec3 u_fill_dir;
uniform vec3 u_sky;
uniform vec3 u_ground;

out vec4 frag_color;

vec3 to_linear(vec3 c) { return c * c; }  // gamma 2, as lit.frag

void main() {
    vec4 base = u_base_color;
#if defined(CROWD_COLOR)
    base *= v_color;
#endif
    if (u_textured) {
        vec4 t = texture(u_texture, v_uv);
        base *= vec4(to_linear(t.rgb), t.a);
    }
    vec3 n = normalize(v_normal);
    vec3 v = normalize(u_eye - v_world);
    if (dot(n, v) < 0.0) n = -n;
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
