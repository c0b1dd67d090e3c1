#version 330 core
// The glass side wall and lid, lit per vertex (Gouraud): the same lighting
// and alpha as the per-fragment shading of mesh.frag.glsl, evaluated at the
// vertices and interpolated, so that llvmpipe shades and blends the large
// translucent area with a single interpolated colour per fragment.
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec4 u_clip;  // the cut-away's plane (lab frame), used while GL_CLIP_DISTANCE0 is on
uniform vec4 u_colour;  // sRGB
uniform float u_alpha_inside;
uniform float u_alpha_outside;
uniform int u_ortho;
uniform vec3 u_light;
uniform vec3 u_up_view;

out vec4 v_colour;  // sRGB, alpha

void main() {
  vec4 lab = u_model * vec4(a_pos, 1.0);
  gl_ClipDistance[0] = dot(u_clip, lab);
  vec4 view_pos = u_view * lab;
  vec3 n = normalize(mat3(u_view) * (mat3(u_model) * a_normal));
  vec3 view = u_ortho != 0 ? vec3(0.0, 0.0, 1.0) : normalize(-view_pos.xyz);
  float nv = dot(n, view);
  bool inside = nv < 0.0;
  if (inside) n = -n;
  float ndl = max(dot(n, u_light), 0.0);
  float hemi = 0.5 + 0.5 * dot(n, u_up_view);
  vec3 ambient = mix(vec3(0.30, 0.29, 0.28), vec3(0.55, 0.57, 0.60), hemi);
  vec3 base = u_colour.rgb * u_colour.rgb;  // gamma 2, as mesh.frag.glsl
  vec3 halfway = normalize(u_light + view);
  float s2 = max(dot(n, halfway), 0.0);
  s2 *= s2; s2 *= s2; s2 *= s2; s2 *= s2; s2 *= s2;  // ^32
  float spec = s2 * step(0.0, ndl);
  vec3 c = base * (ambient + 0.65 * ndl) + vec3(0.25) * spec;
  float grazing = 1.0 - abs(nv);
  float g2 = grazing * grazing;
  float alpha = (inside ? u_alpha_inside : u_alpha_outside) + 0.35 * g2 * g2;
  v_colour = vec4(sqrt(clamp(c, 0.0, 1.0)), clamp(alpha, 0.0, 1.0));
  gl_Position = u_proj * view_pos;
}
