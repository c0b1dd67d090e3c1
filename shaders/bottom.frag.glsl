#version 330 core
// The pan bottom: a lit disk with a procedural polar grid in pan coordinates
// (rings every 2 sigma, spokes every 30 degrees from the first ring out), so
// the orbit and the tilt of the pan read. Lines ~1.5 px wide, antialiased.
#include "shading.glsl"

in vec3 v_view_pos;
in vec3 v_view_normal;
in vec3 v_pan_pos;

uniform vec3 u_colour;      // sRGB base
uniform vec3 u_line_colour; // sRGB lines
uniform float u_sigma;
uniform int u_ortho;
uniform vec3 u_light;
uniform vec3 u_up_view;

layout(location = 0) out vec4 o_colour;

// Coverage of a line at signed distance sd (metres) whose rate per pixel is px.
float lineCoverage(float sd, float px, float min_half_width) {
  px = max(px, 1e-12);
  float half_width = max(0.75 * px, min_half_width);
  return clamp((half_width - abs(sd)) / px + 0.5, 0.0, 1.0);
}

// Normals of the lines at 0, 30, ..., 150 degrees.
const vec2 kSpokeNormals[6] = vec2[6](vec2(0.0, 1.0), vec2(-0.5, 0.8660254), vec2(-0.8660254, 0.5),
                                      vec2(-1.0, 0.0), vec2(-0.8660254, -0.5), vec2(-0.5, -0.8660254));

void main() {
  vec2 p = v_pan_pos.xy;
  vec2 dpdx = dFdx(p), dpdy = dFdy(p);
  float r = length(p);
  float px_r = fwidth(r);  // metres per pixel, radially
  float ring_spacing = 2.0 * u_sigma;
  float s = r / ring_spacing;
  float line = lineCoverage((s - floor(s + 0.5)) * ring_spacing, px_r, 0.03 * u_sigma);
  // Spokes every 30 degrees: six lines through C (no atan: cheap on llvmpipe).
  if (r > ring_spacing * 0.999) {
    for (int k = 0; k < 6; ++k) {
      vec2 normal = kSpokeNormals[k];
      float px = abs(dot(dpdx, normal)) + abs(dot(dpdy, normal));
      line = max(line, lineCoverage(dot(p, normal), px, 0.03 * u_sigma));
    }
  }
  // The centre C: a small dot.
  line = max(line, clamp((0.2 * u_sigma - r) / max(px_r, 1e-12) + 0.5, 0.0, 1.0));

  vec3 n = normalize(v_view_normal);
  vec3 view = u_ortho != 0 ? vec3(0.0, 0.0, 1.0) : normalize(-v_view_pos);
  vec3 base = toLinear(mix(u_colour, u_line_colour, line));
  if (dot(n, view) < 0.0) {  // seen from below
    n = -n;
    base = toLinear(vec3(0.55, 0.55, 0.56));
  }
  float ndl = max(dot(n, u_light), 0.0);
  float hemi = 0.5 + 0.5 * dot(n, u_up_view);
  vec3 ambient = mix(vec3(0.35, 0.34, 0.33), vec3(0.62, 0.63, 0.65), hemi);
  o_colour = vec4(toSrgb(base * (ambient + 0.45 * ndl)), 1.0);
}
