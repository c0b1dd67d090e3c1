#version 330 core
// Lit pan parts: opaque (base band) or glass (the lid; the side wall is lit
// per vertex by glass.vert.glsl with the same formulas of shading.glsl).
#include "shading.glsl"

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

void main() {
  vec3 n = normalize(v_view_normal);
  vec3 view = u_ortho != 0 ? vec3(0.0, 0.0, 1.0) : normalize(-v_view_pos);
  float nv = dot(n, view);
  if (nv < 0.0) n = -n;
  vec3 c = litPan(n, view, toLinear(u_colour.rgb), u_light, u_up_view);
  float alpha = u_glass != 0 ? glassAlpha(nv, u_alpha_inside, u_alpha_outside)
                             : clamp(u_colour.a, 0.0, 1.0);
  o_colour = vec4(toSrgb(c), alpha);
}
