#version 330 core
// Draws vertices the skinning pass already transformed (captured by transform
// feedback into a GPU buffer): skin each vertex once, however often the index
// buffer repeats it. Software rasterisers shade per index, so this is the fast path.

in vec3 in_position;   // skinned, world space
in vec3 in_normal;     // skinned, unnormalised
#if defined(TANGENT)
in vec4 in_tangent;    // skinned xyz, handedness w
out vec4 v_tangent;
#endif
in vec2 in_uv;
in vec4 in_color;
in ivec4 in_joints;    // bind-pose influences, for the heat map only
in vec4 in_weights;
#if defined(INFLUENCES8)
in ivec4 in_joints1;   // influences 5..8 (the primitive's INFLUENCES8 switch)
in vec4 in_weights1;
#endif

uniform mat4 u_view_proj;
uniform int u_heat_joint;  // -1: off

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
out float v_heat;

void main() {
    v_world = in_position;
    v_normal = in_normal;
#if defined(TANGENT)
    v_tangent = in_tangent;
#endif
    v_uv = in_uv;
    v_color = in_color;
    v_heat = dot(in_weights, vec4(equal(in_joints, ivec4(u_heat_joint))));
#if defined(INFLUENCES8)
    v_heat += dot(in_weights1, vec4(equal(in_joints1, ivec4(u_heat_joint))));
#endif
    gl_Position = u_view_proj * vec4(in_position, 1.0);
}
