#version 330 core
// Ground grid and skeleton overlay: coloured world-space lines.
in vec3 in_position;
in vec4 in_color;
uniform mat4 u_view_proj;
out vec4 v_color;
out vec3 v_world;
void main() {
    v_color = in_color;
    v_world = in_position;
    gl_Position = u_view_proj * vec4(in_position, 1.0);
}
