#version 330 core
// Skinned (or static) mesh vertex shader.
//
// Compile-time switches, prepended by viewer/render/programs.py:
//   PALETTE_UBO n | PALETTE_TEXTURE   where the bone palette lives (sized from GL limits)
//   SKIN_LBS | SKIN_DQS               linear blend or dual-quaternion skinning
//   SKINNED                           absent: the static path (node-animated meshes)
//   INFLUENCES8                       JOINTS_1 / WEIGHTS_1: eight influences per vertex
//   MORPH, MORPH_STRIDE 1 | 2 | 3     morph targets (position, + normal, + tangent deltas)
//   TANGENT                           the file's tangents (xyz, handedness w), skinned like the surface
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
#if defined(INFLUENCES8)
in ivec4 in_joints1;  // influences 5..8, still sorted
in vec4 in_weights1;
  #define INFLUENCES 8
#else
  #define INFLUENCES 4  // the common case pays nothing for the eight-influence path
#endif

#if defined(TANGENT)
in vec4 in_tangent;
out vec4 v_tangent;           // skinned xyz (unnormalised), w the handedness: b = cross(n, t) * w
#endif

#if defined(MORPH)
// Every target's deltas in one RGBA32F texture: texel (t * V + v) * MORPH_STRIDE + k (k = 0 the
// position delta, 1 the normal delta, 2 the tangent delta), rows of textureSize().x texels; the non-zero weights as
// (target, weight) texels of an RG32F texture, rows the same way, u_morph_count of them. Any
// number of targets, no uniform limit, and only the active ones cost anything.
uniform sampler2D morph_deltas;
uniform sampler2D morph_weights;
uniform int u_morph_count;  // active targets this frame
uniform int u_vertex_count;

vec4 row_fetch(sampler2D tex, int i) {
    int w = textureSize(tex, 0).x;
    return texelFetch(tex, ivec2(i % w, i / w), 0);
}

// Before skinning, as glTF orders it; the same sum as viewer/anim/morph.py.
void morph(inout vec3 position, inout vec3 normal, inout vec3 tangent) {
    for (int k = 0; k < u_morph_count; ++k) {
        vec2 tw = row_fetch(morph_weights, k).xy;  // (target, weight), exact below 2^24 targets
        float w = tw.y;
        int base = (int(tw.x) * u_vertex_count + gl_VertexID) * MORPH_STRIDE;
        position += w * row_fetch(morph_deltas, base).xyz;
#if MORPH_STRIDE > 1
        normal += w * row_fetch(morph_deltas, base + 1).xyz;
#endif
#if MORPH_STRIDE > 2
        tangent += w * row_fetch(morph_deltas, base + 2).xyz;
#endif
    }
}
#endif

uniform mat4 u_view_proj;
uniform mat4 u_model;         // static meshes: the node's world matrix
uniform int u_max_influences; // 1..8: keep the k largest weights, renormalised
uniform int u_heat_joint;     // skin joint whose weights the heat map shows (-1: off)

out vec3 v_world;             // also the transform-feedback output
out vec3 v_normal;
out vec2 v_uv;
out vec4 v_color;
out float v_heat;             // the heat map joint's weight on this vertex

// The k largest weights (slots 0..k-1, sorted by the reader), renormalised: w0 slots 1-4, w1 5-8.
void limited_weights(out vec4 w0, out vec4 w1) {
    w0 = in_weights;
#if defined(INFLUENCES8)
    w1 = in_weights1;
#else
    w1 = vec4(0.0);
#endif
    for (int i = 0; i < 4; ++i) {
        if (u_max_influences <= i) w0[i] = 0.0;
        if (u_max_influences <= i + 4) w1[i] = 0.0;
    }
    float total = dot(w0, vec4(1.0)) + dot(w1, vec4(1.0));
    if (total > 0.0) {
        w0 /= total;
        w1 /= total;
    } else {
        w0 = vec4(1.0, 0.0, 0.0, 0.0);
    }
}

ivec4 joints1() {
#if defined(INFLUENCES8)
    return in_joints1;
#else
    return ivec4(0);
#endif
}

// Cofactor matrix: the normal matrix (det * inverse transpose) without a divide.
mat3 cofactor(mat3 m) {
    return mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
}

#if defined(SKIN_DQS)
// t_in: a direction in the surface (the tangent), moved like the surface; handed: -1 where the
// skinning mirrors (the tangent's w flips with it), else 1.
void skin(vec3 p_in, vec3 n_in, vec3 t_in, out vec3 position, out vec3 normal, out vec3 tangent,
          out float handed) {
    vec4 w0, w1;
    limited_weights(w0, w1);
    ivec4 j1 = joints1();
    vec4 real0 = palette_fetch(in_joints.x, 0);
    vec4 real = vec4(0.0), dual = vec4(0.0);
    vec3 scale = vec3(0.0);
    for (int i = 0; i < INFLUENCES; ++i) {
        int j = i < 4 ? in_joints[i] : j1[i - 4];
        float wj = i < 4 ? w0[i] : w1[i - 4];
        vec4 r = palette_fetch(j, 0);
        // blend in the first influence's hemisphere
        float wi = dot(r, real0) < 0.0 ? -wj : wj;
        real += wi * r;
        dual += wi * palette_fetch(j, 1);
        scale += wj * palette_fetch(j, 2).xyz;
    }
    float len = length(real);
    real /= len;
    dual /= len;
    vec3 p = p_in * scale;
    vec3 t = 2.0 * (real.w * dual.xyz - dual.w * real.xyz + cross(real.xyz, dual.xyz));
    position = p + 2.0 * cross(real.xyz, cross(real.xyz, p) + real.w * p) + t;
    vec3 n = n_in / scale;
    normal = n + 2.0 * cross(real.xyz, cross(real.xyz, n) + real.w * n);
    vec3 d = t_in * scale;
    tangent = d + 2.0 * cross(real.xyz, cross(real.xyz, d) + real.w * d);
    handed = sign(scale.x * scale.y * scale.z);  // a mirror is a negative scale here
}
#else
mat4 bone(int j) {
    return mat4(palette_fetch(j, 0), palette_fetch(j, 1), palette_fetch(j, 2), palette_fetch(j, 3));
}

void skin(vec3 p_in, vec3 n_in, vec3 t_in, out vec3 position, out vec3 normal, out vec3 tangent,
          out float handed) {
    vec4 w0, w1;
    limited_weights(w0, w1);
    mat4 m = w0.x * bone(in_joints.x) + w0.y * bone(in_joints.y)
           + w0.z * bone(in_joints.z) + w0.w * bone(in_joints.w);
#if defined(INFLUENCES8)
    m += w1.x * bone(in_joints1.x) + w1.y * bone(in_joints1.y)
       + w1.z * bone(in_joints1.z) + w1.w * bone(in_joints1.w);
#endif
    position = (m * vec4(p_in, 1.0)).xyz;
    mat3 basis = mat3(m);
    handed = sign(determinant(basis));
    normal = cofactor(basis) * n_in * handed;
    tangent = basis * t_in;
}
#endif

void main() {
    vec3 position, normal, tangent;
    float handed;
    vec3 p_in = in_position, n_in = in_normal, t_in = vec3(0.0);
#if defined(TANGENT)
    t_in = in_tangent.xyz;
#endif
#if defined(MORPH)
    morph(p_in, n_in, t_in);
#endif
#if defined(SKINNED)
    skin(p_in, n_in, t_in, position, normal, tangent, handed);
#else
    position = (u_model * vec4(p_in, 1.0)).xyz;
    mat3 basis = mat3(u_model);
    handed = sign(determinant(basis));
    normal = cofactor(basis) * n_in * handed;
    tangent = basis * t_in;
#endif
    v_world = position;
    v_normal = normal;
#if defined(TANGENT)
    v_tangent = vec4(tangent, in_tangent.w * handed);
#endif
    v_uv = in_uv;
    v_color = in_color;
    v_heat = dot(in_weights, vec4(equal(in_joints, ivec4(u_heat_joint))));
#if defined(INFLUENCES8)
    v_heat += dot(in_weights1, vec4(equal(in_joints1, ivec4(u_heat_joint))));
#endif
    gl_Position = u_view_proj * vec4(position, 1.0);
}
