#version 330 core
// glTF 2.0 metallic-roughness (the spec's Appendix B BRDF: GGX, Schlick Fresnel, Lambert diffuse,
// mixed by metallic), lit by image-based lighting with the split sum: a GGX-prefiltered
// equirectangular chain for specular, 9 SH coefficients for diffuse irradiance, the (A, B) LUT.
// Then exposure, a tone map and sRGB encoding.
//
// Compile-time switches (viewer/render/programs.py):
//   HAS_BASE_TEX HAS_MR_TEX HAS_NORMAL_TEX HAS_OCCLUSION_TEX HAS_EMISSIVE_TEX   textures present
//   ALPHA_MASK                                                                   discard below cutoff
//   DOUBLE_SIDED                                                                 back faces flip n
//   TONE_ACES | TONE_NEUTRAL                                                     the tone map
// Variants rather than runtime branches: llvmpipe runs both sides of a divergent branch.

in vec3 v_world;
in vec3 v_normal;
in vec2 v_uv;
in vec4 v_color;
in float v_heat;
#if defined(TANGENT)
in vec4 v_tangent;  // the file's tangent, skinned: xyz and the bitangent's sign w
#endif

uniform vec4 u_base_color;
uniform float u_metallic;
uniform float u_roughness;
uniform vec3 u_emissive;           // factor x strength (KHR_materials_emissive_strength)
uniform float u_normal_scale;
uniform float u_occlusion_strength;
uniform float u_alpha_cutoff;
uniform bool u_opaque;             // OPAQUE and MASK write alpha 1
uniform vec3 u_eye;
uniform float u_exposure;          // linear multiplier, 2^EV

uniform sampler2D u_base_tex;      // sRGB, decoded here (srgb_to_linear)
uniform sampler2D u_mr_tex;
uniform sampler2D u_normal_tex;
uniform sampler2D u_occlusion_tex;
uniform sampler2D u_emissive_tex;

uniform sampler2D u_env;           // equirectangular, sqrt-encoded, mip k = roughness k / u_env_lod_max
uniform float u_env_lod_max;
uniform sampler2D u_brdf_lut;      // (A, B): x = n.v, y = roughness
uniform vec3 u_sh[9];              // irradiance / pi

out vec4 frag_color;

const float PI = 3.14159265;

// sRGB -> linear within 0.5% (a cubic fit of the piecewise curve): three multiply-adds, where
// pow() costs a log and an exp per channel on a software rasteriser
vec3 srgb_to_linear(vec3 c) {
    return c * (c * (c * 0.305306011 + 0.682171111) + 0.012522878);
}

vec3 irradiance(vec3 n) {
    return max(u_sh[0] * 0.282095
        + u_sh[1] * (0.488603 * n.y) + u_sh[2] * (0.488603 * n.z) + u_sh[3] * (0.488603 * n.x)
        + u_sh[4] * (1.092548 * n.x * n.y) + u_sh[5] * (1.092548 * n.y * n.z)
        + u_sh[6] * (0.315392 * (3.0 * n.z * n.z - 1.0)) + u_sh[7] * (1.092548 * n.x * n.z)
        + u_sh[8] * (0.546274 * (n.x * n.x - n.y * n.y)), vec3(0.0));
}

vec3 environment(vec3 d, float roughness) {
    // the inverse of environment.py's equirect_directions
    vec2 uv = vec2(atan(d.x, -d.z) * (0.5 / PI) + 0.5, acos(clamp(d.y, -1.0, 1.0)) * (1.0 / PI));
    vec3 e = textureLod(u_env, uv, roughness * u_env_lod_max).rgb;  // row 0 (+y) uploaded first: t = v
    return e * e * 8.0;  // pbr.py's encode_environment: sqrt(L / ENV_RANGE)
}

#if defined(HAS_NORMAL_TEX) && defined(TANGENT)
// The file's tangent frame, as glTF defines it: t made orthogonal to the interpolated normal,
// b = cross(n, t) * w; on a back face the whole frame turns over (as the Khronos sample viewer).
vec3 mapped_normal(vec3 n) {
    float facing = gl_FrontFacing ? 1.0 : -1.0;
    vec3 nf = n * facing;  // the front face's normal
    vec3 t = v_tangent.xyz - nf * dot(nf, v_tangent.xyz);
    t *= inversesqrt(max(dot(t, t), 1e-20));
    vec3 b = cross(nf, t) * (v_tangent.w < 0.0 ? -1.0 : 1.0);
    vec3 m = texture(u_normal_tex, v_uv).xyz * 2.0 - 1.0;
    m.xy *= u_normal_scale;
    return normalize(mat3(t * facing, b * facing, n) * m);
}
#elif defined(HAS_NORMAL_TEX)
// Tangent frame from screen-space derivatives (files without tangents; Schüler's cotangent
// frame): t follows +u, b the image's up (-v, as glTF's normal maps store +Y), so mirrored UVs stay right.
vec3 mapped_normal(vec3 n) {
    vec3 dp1 = dFdx(v_world), dp2 = dFdy(v_world);
    vec2 duv1 = dFdx(v_uv), duv2 = dFdy(v_uv);
    vec3 dp2perp = cross(dp2, n), dp1perp = cross(n, dp1);
    vec3 t = dp2perp * duv1.x + dp1perp * duv2.x;
    vec3 b = -(dp2perp * duv1.y + dp1perp * duv2.y);
    float scale = inversesqrt(max(max(dot(t, t), dot(b, b)), 1e-20));
    vec3 m = texture(u_normal_tex, v_uv).xyz * 2.0 - 1.0;
    m.xy *= u_normal_scale;
    return normalize(mat3(t * scale, b * scale, n) * m);
}
#endif

vec3 tone_map(vec3 c) {
#if defined(TONE_ACES)
    // Stephen Hill's fit of the ACES RRT + ODT (sRGB), with its input and output matrices
    const mat3 aces_in = mat3(0.59719, 0.07600, 0.02840, 0.35458, 0.90834, 0.13383, 0.04823, 0.01566, 0.83777);
    const mat3 aces_out = mat3(1.60475, -0.10208, -0.00327, -0.53108, 1.10813, -0.07276, -0.07367, -0.00605, 1.07602);
    c = aces_in * (c / 0.6);
    c = (c * (c + 0.0245786) - 0.000090537) / (c * (0.983729 * c + 0.4329510) + 0.238081);
    return clamp(aces_out * c, 0.0, 1.0);
#else
    // Khronos PBR Neutral: the base colour survives for albedos under ~0.8, highlights compress to white
    const float start = 0.8 - 0.04;
    const float desaturation = 0.15;
    float x = min(c.r, min(c.g, c.b));
    float offset = x < 0.08 ? x - 6.25 * x * x : 0.04;
    c -= offset;
    float peak = max(c.r, max(c.g, c.b));
    if (peak < start) return c;
    const float d = 1.0 - start;
    float new_peak = 1.0 - d * d / (peak + d - start);
    c *= new_peak / peak;
    float g = 1.0 - 1.0 / (desaturation * (peak - new_peak) + 1.0);
    return mix(c, vec3(new_peak), g);
#endif
}

void main() {
    vec4 base = u_base_color * v_color;
#if defined(HAS_BASE_TEX)
    vec4 tex = texture(u_base_tex, v_uv);
    base *= vec4(srgb_to_linear(tex.rgb), tex.a);
#endif
#if defined(ALPHA_MASK)
    if (base.a < u_alpha_cutoff) discard;
#endif
#if defined(UNLIT)
    // KHR_materials_unlit: the base colour straight to the screen (no light, no tone map)
    frag_color = vec4(pow(clamp(base.rgb, 0.0, 1.0), vec3(1.0 / 2.2)), u_opaque ? 1.0 : base.a);
    return;
#endif
    float metallic = u_metallic, roughness = u_roughness;
#if defined(HAS_MR_TEX)
    vec4 mr = texture(u_mr_tex, v_uv);
    roughness *= mr.g;
    metallic *= mr.b;
#endif
    roughness = clamp(roughness, 0.03, 1.0);
    vec3 n = normalize(v_normal);
#if defined(DOUBLE_SIDED)
    if (!gl_FrontFacing) n = -n;
#endif
#if defined(HAS_NORMAL_TEX)
    n = mapped_normal(n);
#endif
    vec3 v = normalize(u_eye - v_world);
    float n_dot_v = dot(n, v);
    if (n_dot_v < 0.0) {  // normals facing away (interpolation, normal maps): bend them back to the viewer
        n = normalize(n - v * (n_dot_v * 1.01));
        n_dot_v = dot(n, v);
    }
    n_dot_v = clamp(n_dot_v, 1e-3, 1.0);
    vec3 r = reflect(-v, n);
    vec2 ab = texture(u_brdf_lut, vec2(n_dot_v, roughness)).rg;
    vec3 f0 = mix(vec3(0.04), base.rgb, metallic);
    vec3 specular = environment(r, roughness) * (f0 * ab.x + ab.y);
    // fresnel_mix: the dielectric's diffuse only gets what its specular layer leaves
    vec3 diffuse = irradiance(n) * base.rgb * (1.0 - metallic) * (1.0 - (0.04 * ab.x + ab.y));
    float ao = 1.0;
#if defined(HAS_OCCLUSION_TEX)
    ao = 1.0 + u_occlusion_strength * (texture(u_occlusion_tex, v_uv).r - 1.0);
#endif
    vec3 color = (diffuse + specular) * ao;
    vec3 emissive = u_emissive;
#if defined(HAS_EMISSIVE_TEX)
    emissive *= srgb_to_linear(texture(u_emissive_tex, v_uv).rgb);
#endif
    color += emissive;
    color = tone_map(color * u_exposure);
    frag_color = vec4(pow(color, vec3(1.0 / 2.2)), u_opaque ? 1.0 : base.a);
}
