"""GLSL 3.30 sources. One program draws every layer: each vertex carries an object index
into a uniform array of model matrices and tints, so a layer (the kit, the drummer) is one
static VBO and posing a frame only rewrites those arrays."""
from __future__ import annotations

VERTEX = """
#version 330
#define N_OBJ {n_obj}
uniform mat4 u_viewproj;
uniform mat4 u_model[N_OBJ];
uniform vec4 u_tint[N_OBJ];
in vec3 in_pos;
in vec3 in_nrm;
in vec3 in_col;
in vec4 in_mat;
in float in_obj;
out vec3 v_pos;
out vec3 v_nrm;
out vec3 v_col;
out vec4 v_mat;
void main() {
    int k = int(in_obj + 0.5);
    vec4 wp = u_model[k] * vec4(in_pos, 1.0);
    v_pos = wp.xyz;
    v_nrm = mat3(u_model[k]) * in_nrm;
    vec4 t = u_tint[k];
    v_col = mix(in_col, t.rgb, t.a);
    v_mat = in_mat;
    gl_Position = u_viewproj * wp;
}
"""

FRAGMENT = """
#version 330
uniform vec3 u_eye;
uniform vec3 u_light_dir[3];
uniform vec3 u_light_col[3];
uniform vec3 u_sky;
uniform vec3 u_ground;
uniform int u_textures;
in vec3 v_pos;
in vec3 v_nrm;
in vec3 v_col;
in vec4 v_mat;
out vec4 f_color;

vec3 planks(vec3 p, vec3 base) {
    // Floor boards 12 cm wide along Z with staggered joints: just enough to read depth.
    float row = floor(p.x / 0.12);
    float along = p.z + row * 0.37;
    float seam = step(0.96, fract(p.x / 0.12)) + step(0.985, fract(along / 0.9));
    float tone = 0.85 + 0.15 * fract(sin(row * 12.9898) * 43758.5453);
    return base * tone * (1.0 - 0.35 * clamp(seam, 0.0, 1.0));
}

void main() {
    if (v_mat.w > 0.5 && v_mat.w < 1.5) {
        f_color = vec4(v_col, 1.0);
        return;
    }
    vec3 base = v_col;
    if (v_mat.w > 1.5) {
        // Matte room surfaces (most of the picture's pixels): ambient and diffuse only,
        // which keeps llvmpipe's per-pixel cost down.
        if (u_textures != 0 && v_mat.w < 2.5) base = planks(v_pos, base);
        vec3 nm = normalize(v_nrm);
        vec3 cm = base * mix(u_ground, u_sky, 0.5 + 0.5 * nm.y);
        for (int i = 0; i < 3; i++) cm += u_light_col[i] * base * max(dot(nm, -u_light_dir[i]), 0.0);
        f_color = vec4(min(cm, vec3(1.0)), 1.0);
        return;
    }
    vec3 n = normalize(v_nrm);
    vec3 v = normalize(u_eye - v_pos);
    if (dot(n, v) < 0.0) n = -n;  // light both sides: some model files lie about winding
    float spec_k = v_mat.x;
    float shin = v_mat.y;
    float metal = v_mat.z;
    vec3 spec_col = mix(vec3(1.0), base, metal);
    vec3 c = base * mix(u_ground, u_sky, 0.5 + 0.5 * n.y) * (1.0 - 0.4 * metal);
    // The key light gives the Blinn-Phong highlight; fill and rim only diffuse light,
    // which halves the per-pixel cost on llvmpipe and is hard to tell apart.
    vec3 l = -u_light_dir[0];
    float d = max(dot(n, l), 0.0);
    float s = d > 0.0 ? pow(max(dot(n, normalize(l + v)), 0.0), shin) * spec_k : 0.0;
    c += u_light_col[0] * (base * d * (1.0 - 0.5 * metal) + spec_col * s);
    for (int i = 1; i < 3; i++) {
        c += u_light_col[i] * base * max(dot(n, -u_light_dir[i]), 0.0) * (1.0 - 0.5 * metal);
    }
    // A cheap environment for metals: a bright ceiling and a darker floor reflected.
    vec3 r = reflect(-v, n);
    vec3 env = mix(vec3(0.42, 0.32, 0.22), vec3(0.95, 0.95, 1.0), smoothstep(-0.15, 0.35, r.y));
    c += metal * spec_k * 0.75 * env * spec_col;
    c += metal * 0.30 * base * u_sky;  // room light bouncing under a cymbal keeps it bronze
    f_color = vec4(min(c, vec3(1.0)), 1.0);
}
"""
