#version 330 core
// Draws vertices the skinning pass already transformed (captured by transform
// feedback into a GPU buffer): skin each vertex once, however often the index
// buffer repeats it. Software rasterisers shade per index, so this is the fast path.

in vec3 in_position;   // skinned, world space
in vec3 in_normal;     // skinned, unnormalised
in vec2 in_uv;
in vec4 in_color;

uniform mat4 u_view_proj;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;

void main() {
    v_world = in_position;
    v_normal = in_normal;
    v_uv = in_uv;
    v_color = in_color;
    gl_Position = u_view_proj * vec4(in_position, 1.0);
}
