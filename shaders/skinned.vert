#version 330 core
// Skinned (or static) mesh vertex shader.
//
// Compile-time switches, prepended by viewer/render/programs.py:
//   PALETTE_UBO n | PALETTE_TEXTURE   where the bone palette lives (sized from GL limits)
//   SKIN_LBS | SKIN_DQS               linear blend or dual-quaternion skinning
//   SKINNED                           absent: the static path (node-animated meshes)
// Separate variants rather than runtime branches: on a software rasteriser
// (llvmpipe) every lane pays for both sides of a branch.
// The palette is a flat array of vec4: LBS stores each joint's matrix as its four
// columns (stride 4), DQS its real part, dual part and scale (stride 3).

#if defined(SKIN_DQS)
  #define STRIDE 3
#else
  #define STRIDE 4
#endif

#if defined(PALETTE_UBO)
layout(std140) uniform Palette { vec4 palette_data[PALETTE_UBO]; };
vec4 palette_fetch(int joint, int row) { return palette_data[joint * STRIDE + row]; }
#else
uniform sampler2D palette_tex;  // RGBA32F, one row per joint, STRIDE texels wide
vec4 palette_fetch(int joint, int row) { return texelFetch(palette_tex, ivec2(row, joint), 0); }
#endif

in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
in vec4 in_color;
in ivec4 in_joints;
in vec4 in_weights;   // sorted largest first by the reader

uniform mat4 u_view_proj;
uniform mat4 u_model;         // static meshes: the node's world matrix
uniform int u_max_influences; // 1..4: keep the k largest weights, renormalised
uniform int u_heat_joint;     // skin joint whose weights the heat map shows (-1: off)

out vec3 v_world;             // also the transform-feedback output
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
out float v_heat;             // the heat map joint's weight on this vertex

vec4 limited_weights() {
    vec4 w = in_weights;
    if (u_max_influences < 4) w.w = 0.0;
    if (u_max_influences < 3) w.z = 0.0;
    if (u_max_influences < 2) w.y = 0.0;
    float total = w.x + w.y + w.z + w.w;
    return total > 0.0 ? w / total : vec4(1.0, 0.0, 0.0, 0.0);
}

// Cofactor matrix: the normal matrix (det * inverse transpose) without a divide.
mat3 cofactor(mat3 m) {
    return mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
}

#if defined(SKIN_DQS)
void skin(out vec3 position, out vec3 normal) {
    vec4 w = limited_weights();
    vec4 real0 = palette_fetch(in_joints.x, 0);
    vec4 real = vec4(0.0), dual = vec4(0.0);
    vec3 scale = vec3(0.0);
    for (int i = 0; i < 4; ++i) {
        int j = in_joints[i];
        vec4 r = palette_fetch(j, 0);
        // blend in the first influence's hemisphere
        float wi = dot(r, real0) < 0.0 ? -w[i] : w[i];
        real += wi * r;
        dual += wi * palette_fetch(j, 1);
        scale += w[i] * palette_fetch(j, 2).xyz;
    }
    float len = length(real);
    real /= len;
    dual /= len;
    vec3 p = in_position * scale;
    vec3 t = 2.0 * (real.w * dual.xyz - dual.w * real.xyz + cross(real.xyz, dual.xyz));
    position = p + 2.0 * cross(real.xyz, cross(real.xyz, p) + real.w * p) + t;
    vec3 n = in_normal / scale;
    normal = n + 2.0 * cross(real.xyz, cross(real.xyz, n) + real.w * n);
}
#else
mat4 bone(int j) {
    return mat4(palette_fetch(j, 0), palette_fetch(j, 1), palette_fetch(j, 2), palette_fetch(j, 3));
}

void skin(out vec3 position, out vec3 normal) {
    vec4 w = limited_weights();
    mat4 m = w.x * bone(in_joints.x) + w.y * bone(in_joints.y)
           + w.z * bone(in_joints.z) + w.w * bone(in_joints.w);
    position = (m * vec4(in_position, 1.0)).xyz;
    mat3 basis = mat3(m);
    normal = cofactor(basis) * in_normal * sign(determinant(basis));
}
#endif

void main() {
    vec3 position, normal;
#if defined(SKINNED)
    skin(position, normal);
#else
    position = (u_model * vec4(in_position, 1.0)).xyz;
    mat3 basis = mat3(u_model);
    normal = cofactor(basis) * in_normal * sign(determinant(basis));
#endif
    v_world = position;
    v_normal = normal;
    v_uv = in_uv;
    v_color = in_color;
    v_heat = dot(in_weights, vec4(equal(in_joints, ivec4(u_heat_joint))));
    gl_Position = u_view_proj * vec4(position, 1.0);
}
