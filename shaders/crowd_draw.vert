#version 330 core
// Draws the crowd's skinning pass output (with crowd.frag): every visible instance in one indexed draw
// (the index buffer repeats the character's triangles with an offset of V per instance).

in vec3 in_position;  // skinned, world space
in vec3 in_normal;
in vec2 in_uv;
#if defined(CROWD_COLOR)
in vec4 in_color;
#endif

uniform mat4 u_view_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
#if defined(CROWD_COLOR)
out vec4 v_color;
#endif

void main() {
    v_world = in_position;
    v_normal = in_normal;
    v_uv = in_uv;
#if defined(CROWD_COLOR)
    v_color = in_color;
#endif
    gl_Position = u_view_proj * vec4(in_position, 1.0);
}
