#version 330 core
// The glass side wall, lit per vertex (Gouraud): the lighting and alpha of
// the per-fragment shading of mesh.frag.glsl (shading.glsl), evaluated at
// the vertices and interpolated, so that llvmpipe shades and blends the large
// translucent area with a single interpolated colour per fragment.
#include "pan_vertex.glsl"
#include "shading.glsl"

uniform vec4 u_colour;  // sRGB
uniform float u_alpha_inside;
uniform float u_alpha_outside;
uniform int u_ortho;
uniform vec3 u_light;
uniform vec3 u_up_view;

out vec4 v_colour;  // sRGB, alpha

void main() {
  vec4 view_pos = placePanVertex();
  vec3 n = normalize(panViewNormal());
  vec3 view = u_ortho != 0 ? vec3(0.0, 0.0, 1.0) : normalize(-view_pos.xyz);
  float nv = dot(n, view);
  if (nv < 0.0) n = -n;
  vec3 c = litPan(n, view, toLinear(u_colour.rgb), u_light, u_up_view);
  v_colour = vec4(toSrgb(c), glassAlpha(nv, u_alpha_inside, u_alpha_outside));
}
