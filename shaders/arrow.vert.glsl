#version 330 core
// Scene arrows: one screen-space quad per arrow (four vertices carrying the
// same arrow, two indexed triangles) from the tail to the tip, wide enough for
// the outline of the shaft and of the head plus a 1-pixel margin; the shapes
// are made in arrow.frag.glsl from the distances to the shaft and the head.
// The neck (where the head begins) is the point `neck` of the way from the
// tip back to the tail (lab frame). The quad has the depth of the arrow's
// line, extended past its ends.
layout(location = 0) in vec4 a_tail;  // lab xyz, neck: fraction of the tip-to-tail line
layout(location = 1) in vec4 a_tip;   // lab xyz, head length [pixels]
layout(location = 2) in float a_corner;  // (tail, -), (tail, +), (tip, -), (tip, +)

uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec2 u_viewport;  // width, height in pixels
uniform vec4 u_clip;      // the cut-away's plane (lab frame), used while GL_CLIP_DISTANCE0 is on
// Half widths [pixels]: the outline's shaft, head base beyond the core's head,
// tip; the core's shaft.
uniform vec4 u_widths;

noperspective out vec2 v_px;     // this fragment, pixels
flat out vec2 v_tail, v_neck, v_tip;  // pixels
flat out float v_head_hw;        // the core's head half width at the neck, pixels

vec4 toClip(vec3 lab) {
  return u_proj * (u_view * vec4(lab, 1.0));
}

vec2 toPixels(vec4 clip) {
  return (clip.xy / clip.w * 0.5 + 0.5) * u_viewport;
}

void main() {
  int corner = int(a_corner + 0.5);
  bool at_tip = corner >= 2;
  vec3 neck_lab = mix(a_tip.xyz, a_tail.xyz, a_tail.w);
  gl_ClipDistance[0] = dot(u_clip, vec4(at_tip ? a_tip.xyz : a_tail.xyz, 1.0));
  vec4 c0 = toClip(a_tail.xyz), c1 = toClip(a_tip.xyz), cn = toClip(neck_lab);
  if (c0.w <= 0.0 || c1.w <= 0.0) {  // behind the eye: drop the arrow
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  vec2 s0 = toPixels(c0), s1 = toPixels(c1);
  vec2 d = s1 - s0;
  float len = length(d);
  d = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  float head_hw = 0.4 * a_tip.w;
  // Round caps at the tail (the outline's shaft) and the tip (its point).
  float behind = u_widths.x + 1.0, beyond = u_widths.z + 1.0;
  float reach = max(u_widths.x, head_hw + u_widths.y) + 1.0;
  float side = (corner % 2 == 0) ? -1.0 : 1.0;
  float along = at_tip ? len + beyond : -behind;  // pixels from the tail
  vec2 s = s0 + d * along + vec2(-d.y, d.x) * side * reach;
  float z0 = c0.z / c0.w, z1 = c1.z / c1.w;
  float z = len > 1e-6 ? mix(z0, z1, along / len) : z0;
  v_px = s;
  v_tail = s0;
  v_neck = toPixels(cn);
  v_tip = s1;
  v_head_hw = head_hw;
  gl_Position = vec4(s / u_viewport * 2.0 - 1.0, z, 1.0);
}
