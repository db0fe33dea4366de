#version 330 core
// The ground quad under the character, y = u_ground_y, covering the shadow map's rectangle.
uniform mat4 u_view_proj;
uniform vec3 u_center;   // the square's centre on the ground
uniform vec2 u_half;     // half its sides along x and z
uniform float u_ground_y;
out vec2 v_uv;

void main() {
    vec2 q = vec2(gl_VertexID == 1 || gl_VertexID == 3 ? 1.0 : 0.0, gl_VertexID >= 2 ? 1.0 : 0.0);
    v_uv = q;
    vec3 p = vec3(u_center.x + (q.x * 2.0 - 1.0) * u_half.x, u_ground_y, u_center.z + (q.y * 2.0 - 1.0) * u_half.y);
    gl_Position = u_view_proj * vec4(p, 1.0);
}
