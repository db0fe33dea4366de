#version 330 core
// The ground shadow's caster pass: coverage of the character projected onto the ground plane.
in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
in float v_heat;
out vec4 frag_color;

void main() {
    frag_color = vec4(1.0);
}
