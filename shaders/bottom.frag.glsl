#version 330 core
// The pan bottom: a lit disk with a procedural polar grid in pan coordinates
// (rings every 2 sigma, spokes every 30 degrees from the first ring out), so
// the orbit and the tilt of the pan read. Lines ~1.5 px wide, antialiased.
// The disk is flat: its normal, and so its lighting, is the same at every
// fragment, and the renderer passes the lit colours of the bottom and of its
// lines (gamma 2: sqrt(c^2 light) = c sqrt(light), so the lit mix of the two
// is the mix of the lit two).
in vec2 v_pan_pos;

uniform vec3 u_lit_colour;       // sRGB, lit
uniform vec3 u_lit_line_colour;  // sRGB, lit
uniform float u_sigma;

layout(location = 0) out vec4 o_colour;

// Coverage of a line at signed distance sd (metres) whose rate per pixel is px.
float lineCoverage(float sd, float px, float min_half_width) {
  px = max(px, 1e-12);
  float half_width = max(0.75 * px, min_half_width);
  return clamp((half_width - abs(sd)) / px + 0.5, 0.0, 1.0);
}

// Normals of the spokes at 0, 30, 60 and 90 degrees; those at 120 and 150
// degrees are the ones at 60 and 30 mirrored.
const vec2 kSpokeNormals[4] =
    vec2[4](vec2(0.0, 1.0), vec2(-0.5, 0.8660254), vec2(-0.8660254, 0.5), vec2(-1.0, 0.0));

void main() {
  vec2 p = v_pan_pos;
  vec2 dpdx = dFdx(p), dpdy = dFdy(p);
  float r = length(p);
  float px_r = fwidth(r);  // metres per pixel, radially
  float ring_spacing = 2.0 * u_sigma;
  float s = r / ring_spacing;
  float line = lineCoverage((s - floor(s + 0.5)) * ring_spacing, px_r, 0.03 * u_sigma);
  // Spokes every 30 degrees: six lines through C (no atan: cheap on llvmpipe),
  // folded into the first quadrant; from the first ring out, a fragment is
  // within a line's width of one spoke of each mirrored pair at most.
  if (r > ring_spacing * 0.999) {
    vec2 mirror = vec2(p.x < 0.0 ? -1.0 : 1.0, p.y < 0.0 ? -1.0 : 1.0);
    vec2 q = mirror * p, dqdx = mirror * dpdx, dqdy = mirror * dpdy;
    for (int k = 0; k < 4; ++k) {
      vec2 normal = kSpokeNormals[k];
      float px = abs(dot(dqdx, normal)) + abs(dot(dqdy, normal));
      line = max(line, lineCoverage(dot(q, normal), px, 0.03 * u_sigma));
    }
  }
  // The centre C: a small dot.
  line = max(line, clamp((0.2 * u_sigma - r) / max(px_r, 1e-12) + 0.5, 0.0, 1.0));
  o_colour = vec4(clamp(mix(u_lit_colour, u_lit_line_colour, line), 0.0, 1.0), 1.0);
}
