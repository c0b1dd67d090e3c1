#version 330 core
// Lit pan parts: opaque (rims, base) or glass (the lid; the side wall is lit
// per vertex by glass.vert.glsl with the same formulas: translucent,
// stronger where seen from inside, i.e. the far half, and at grazing angles).
in vec3 v_view_pos;
in vec3 v_view_normal;
in vec3 v_pan_pos;

uniform vec4 u_colour;      // sRGB, alpha for opaque parts
uniform int u_glass;        // 1: translucent wall/lid
uniform float u_alpha_inside;
uniform float u_alpha_outside;
uniform int u_ortho;
uniform vec3 u_light;
uniform vec3 u_up_view;

layout(location = 0) out vec4 o_colour;

// Gamma 2 instead of 2.2: pow() costs llvmpipe ~4 ms per megapixel, sqrt
// is nearly free.
vec3 toLinear(vec3 c) { return c * c; }
vec3 toSrgb(vec3 c) { return sqrt(clamp(c, 0.0, 1.0)); }

void main() {
  vec3 n = normalize(v_view_normal);
  vec3 view = u_ortho != 0 ? vec3(0.0, 0.0, 1.0) : normalize(-v_view_pos);
  float nv = dot(n, view);
  bool inside = nv < 0.0;
  if (inside) n = -n;
  float ndl = max(dot(n, u_light), 0.0);
  float hemi = 0.5 + 0.5 * dot(n, u_up_view);
  vec3 ambient = mix(vec3(0.30, 0.29, 0.28), vec3(0.55, 0.57, 0.60), hemi);
  vec3 base = toLinear(u_colour.rgb);
  vec3 halfway = normalize(u_light + view);
  float s2 = max(dot(n, halfway), 0.0);
  s2 *= s2; s2 *= s2; s2 *= s2; s2 *= s2; s2 *= s2;  // ^32, cheaper than pow
  float spec = s2 * step(0.0, ndl);
  vec3 c = base * (ambient + 0.65 * ndl) + vec3(0.25) * spec;
  float alpha = u_colour.a;
  if (u_glass != 0) {
    float grazing = 1.0 - abs(nv);
    float g2 = grazing * grazing;
    alpha = (inside ? u_alpha_inside : u_alpha_outside) + 0.35 * g2 * g2;
  }
  o_colour = vec4(toSrgb(c), clamp(alpha, 0.0, 1.0));
}
