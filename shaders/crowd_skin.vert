#version 330 core
// The crowd's skinning pass: every vertex of every visible instance once, in one instanced
// draw captured by transform feedback (instance-major: instance i's vertices at i * V).
// gl_InstanceID picks the instance's row of the one palette texture; the palettes are in
// world space already (the instance's placement is folded in on the CPU).

uniform sampler2D palette_tex;  // RGBA32F, row i = visible instance i, texel 4 j + c = column c of joint j

in vec3 in_position;
in vec3 in_normal;
in vec2 in_uv;
#if defined(CROWD_COLOR)
in vec4 in_color;
#endif
in ivec4 in_joints;
in vec4 in_weights;

out vec3 v_world;
out vec3 v_normal;
out vec2 v_uv;
#if defined(CROWD_COLOR)
out vec4 v_color;  // only where the primitive has vertex colours: every captured float costs
#endif

mat4 bone(int j) {
    int x = 4 * j;
    return mat4(texelFetch(palette_tex, ivec2(x, gl_InstanceID), 0),
                texelFetch(palette_tex, ivec2(x + 1, gl_InstanceID), 0),
                texelFetch(palette_tex, ivec2(x + 2, gl_InstanceID), 0),
                texelFetch(palette_tex, ivec2(x + 3, gl_InstanceID), 0));
}

// Cofactor matrix: the normal matrix (det * inverse transpose) without a divide.
mat3 cofactor(mat3 m) {
    return mat3(cross(m[1], m[2]), cross(m[2], m[0]), cross(m[0], m[1]));
}

void main() {
    float total = in_weights.x + in_weights.y + in_weights.z + in_weights.w;
    vec4 w = total > 0.0 ? in_weights / total : vec4(1.0, 0.0, 0.0, 0.0);
    mat4 m = w.x * bone(in_joints.x) + w.y * bone(in_joints.y)
           + w.z * bone(in_joints.z) + w.w * bone(in_joints.w);
    v_world = (m * vec4(in_position, 1.0)).xyz;
    mat3 basis = mat3(m);
    v_normal = cofactor(basis) * in_normal * sign(determinant(basis));
    v_uv = in_uv;
#if defined(CROWD_COLOR)
    v_color = in_color;
#endif
    gl_Position = vec4(v_world, 1.0);
}
