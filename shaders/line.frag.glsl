#version 330 core
// Coverage from the pixel distance to the segment (half width interpolated
// along it, so a zero end width makes an arrow head). u_tube shades the
// line as a lit tube (rims), else it is flat (guides).
noperspective in vec2 v_px;
flat in vec2 v_s0, v_s1;
flat in vec2 v_hw;
flat in vec2 v_caps;
flat in vec4 v_colour;

uniform int u_tube;

layout(location = 0) out vec4 o_colour;

void main() {
  vec2 seg = v_s1 - v_s0;
  float len2 = max(dot(seg, seg), 1e-12);
  float t = dot(v_px - v_s0, seg) / len2;
  float tc = clamp(t, 0.0, 1.0);
  float hw = mix(v_hw.x, v_hw.y, tc);
  vec2 off = v_px - (v_s0 + tc * seg);
  float len = sqrt(len2);
  vec2 dir = seg / len;
  float across = dot(off, vec2(-dir.y, dir.x));  // signed, perpendicular
  float dist = length(off);
  float coverage;
  if ((t < 0.0 && v_caps.x < 0.5) || (t > 1.0 && v_caps.y < 0.5)) {
    // Flat cap: perpendicular distance, faded over the pixel beyond the end.
    float beyond = t < 0.0 ? -t * len : (t - 1.0) * len;
    coverage = clamp(hw - abs(across) + 0.5, 0.0, 1.0) * clamp(0.5 - beyond, 0.0, 1.0);
  } else {
    coverage = clamp(hw - dist + 0.5, 0.0, 1.0);
  }
  // No discard where the coverage is 0: alpha 0 blends to the pixel as it
  // was, and the lines write no depth, so llvmpipe may test depth before
  // shading (a discard makes it shade first).
  vec3 c = v_colour.rgb;
  if (u_tube != 0) {
    // Tube normal: across the line in the screen plane, bulging to the eye;
    // lit from the upper left of the picture.
    float s = clamp(across / max(hw, 1e-3), -1.0, 1.0);
    vec3 n = vec3(s * vec2(-dir.y, dir.x), sqrt(1.0 - s * s));
    vec3 light = normalize(vec3(-0.45, 0.65, 0.62));
    float lit = 0.55 + 0.55 * max(dot(n, light), 0.0);
    float h = max(dot(n, normalize(light + vec3(0.0, 0.0, 1.0))), 0.0);
    h *= h; h *= h; h *= h; h *= h;
    c = c * lit + vec3(0.22) * h;
  }
  o_colour = vec4(c, v_colour.a * coverage);
}
