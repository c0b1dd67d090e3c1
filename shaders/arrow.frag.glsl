#version 330 core
// A scene arrow: the dark outline of the shaft and of the head, then the
// white shaft and head over it, composed here in that order as four layers
// (each the coverage of a segment, line.frag.glsl's: the half width
// interpolated along it, round or flat ends) and blended once, premultiplied.
noperspective in vec2 v_px;
flat in vec2 v_tail, v_neck, v_tip;
flat in float v_head_hw;

uniform vec4 u_widths;  // see arrow.vert.glsl
uniform vec4 u_outline;  // colour, alpha
uniform vec4 u_core;

layout(location = 0) out vec4 o_colour;

// Coverage of the segment a -> b with half widths hw0, hw1 and round (1) or
// flat (0) caps.
float segmentCoverage(vec2 a, vec2 b, float hw0, float hw1, bool round0, bool round1) {
  vec2 seg = b - a;
  float len2 = max(dot(seg, seg), 1e-12);
  float t = dot(v_px - a, seg) / len2;
  float tc = clamp(t, 0.0, 1.0);
  float hw = mix(hw0, hw1, tc);
  vec2 off = v_px - (a + tc * seg);
  if ((t < 0.0 && !round0) || (t > 1.0 && !round1)) {
    float len = sqrt(len2);
    float across = dot(off, vec2(-seg.y, seg.x)) / len;
    float beyond = t < 0.0 ? -t * len : (t - 1.0) * len;
    return clamp(hw - abs(across) + 0.5, 0.0, 1.0) * clamp(0.5 - beyond, 0.0, 1.0);
  }
  return clamp(hw - length(off) + 0.5, 0.0, 1.0);
}

void main() {
  float layers[4] = float[4](
      u_outline.a * segmentCoverage(v_tail, v_neck, u_widths.x, u_widths.x, true, false),
      u_outline.a * segmentCoverage(v_neck, v_tip, v_head_hw + u_widths.y, u_widths.z, false, true),
      u_core.a * segmentCoverage(v_tail, v_neck, u_widths.w, u_widths.w, true, false),
      u_core.a * segmentCoverage(v_neck, v_tip, v_head_hw, 0.0, false, false));
  vec3 colour = vec3(0.0);  // premultiplied
  float alpha = 0.0;
  for (int k = 0; k < 4; ++k) {
    vec3 c = k < 2 ? u_outline.rgb : u_core.rgb;
    colour = c * layers[k] + (1.0 - layers[k]) * colour;
    alpha = layers[k] + (1.0 - layers[k]) * alpha;
  }
  // Alpha 0 (colour 0) leaves the pixel as it was: no discard, so that
  // llvmpipe may test depth before shading (the arrows write no depth).
  o_colour = vec4(colour, alpha);
}
