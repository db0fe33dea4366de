#version 330 core
// Draws the crowd's skinning pass output: every visible instance in one indexed draw
// (the index buffer repeats the character's triangles with an offset of V per instance).

in vec3 in_position;  // skinned, world space
in vec3 in_normal;
in vec2 in_uv;
in vec4 in_color;

uniform mat4 u_view_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
out float v_heat;

void main() {
    v_world = in_position;
    v_normal = in_normal;
    v_uv = in_uv;
    v_color = in_color;
    v_heat = 0.0;
    gl_Position = u_view_proj * vec4(in_position, 1.0);
}
