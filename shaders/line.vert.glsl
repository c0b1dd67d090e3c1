#version 330 core
// Antialiased lines for the rims and the guides: one screen-space quad per
// segment (four vertices carrying the same segment, two indexed triangles),
// wide enough for the segment's half widths, round or
// flat caps and a 1-pixel margin. Half widths are in pixels, or in metres
// (u_world_width = 1: projected at each end, at least 0.75 px). The quad has
// the segment's depth, moved towards the eye by u_depth_offset metres (a
// rim drawn as a tube's near side, so the bottom next to it does not hide it).
layout(location = 0) in vec4 a_p0;      // lab start (xyz), half width (w)
layout(location = 1) in vec4 a_p1;      // lab end (xyz), half width (w)
layout(location = 2) in vec4 a_colour;  // sRGB + alpha
layout(location = 3) in vec3 a_caps;    // 1 = round cap at the start / end, 0 = flat; quad corner 0..3

uniform mat4 u_view;
uniform mat4 u_proj;
uniform int u_ortho;
uniform int u_world_width;
uniform float u_px_per_m;      // perspective: pixels per metre at unit depth; ortho: pixels per metre
uniform float u_depth_offset;  // metres towards the eye
uniform vec2 u_viewport;       // width, height in pixels
uniform vec4 u_clip;           // the cut-away's plane (lab frame), used while GL_CLIP_DISTANCE0 is on

noperspective out vec2 v_px;   // this fragment, pixels
flat out vec2 v_s0, v_s1;      // segment ends, pixels
flat out vec2 v_hw;            // half widths at the ends, pixels
flat out vec2 v_caps;
flat out vec4 v_colour;

void main() {
  int corner = int(a_caps.z + 0.5);  // (start, -), (start, +), (end, -), (end, +)
  int end = corner / 2;
  gl_ClipDistance[0] = dot(u_clip, vec4(end == 0 ? a_p0.xyz : a_p1.xyz, 1.0));
  float side = (corner % 2 == 0) ? -1.0 : 1.0;
  vec3 e0 = (u_view * vec4(a_p0.xyz, 1.0)).xyz, e1 = (u_view * vec4(a_p1.xyz, 1.0)).xyz;
  if (u_ortho != 0) {
    e0.z += u_depth_offset;
    e1.z += u_depth_offset;
  } else {
    e0 -= u_depth_offset * normalize(e0);
    e1 -= u_depth_offset * normalize(e1);
  }
  vec4 c0 = u_proj * vec4(e0, 1.0), c1 = u_proj * vec4(e1, 1.0);
  if (c0.w <= 0.0 || c1.w <= 0.0) {  // behind the eye: drop the segment
    gl_Position = vec4(2.0, 2.0, 2.0, 1.0);
    return;
  }
  vec3 n0 = c0.xyz / c0.w, n1 = c1.xyz / c1.w;
  vec2 s0 = (n0.xy * 0.5 + 0.5) * u_viewport, s1 = (n1.xy * 0.5 + 0.5) * u_viewport;
  vec2 hw = vec2(a_p0.w, a_p1.w);
  if (u_world_width != 0) {
    hw = u_ortho != 0 ? hw * u_px_per_m : hw * u_px_per_m / vec2(-e0.z, -e1.z);
    hw = max(hw, vec2(0.75));
  }
  vec2 d = s1 - s0;
  float len = length(d);
  d = len > 1e-6 ? d / len : vec2(1.0, 0.0);
  vec2 nrm = vec2(-d.y, d.x);
  float reach = max(hw.x, hw.y) + 1.0;
  vec2 s = end == 0 ? s0 - d * (a_caps.x * hw.x + 1.0) : s1 + d * (a_caps.y * hw.y + 1.0);
  s += nrm * side * reach;
  v_px = s;
  v_s0 = s0;
  v_s1 = s1;
  v_hw = hw;
  v_caps = a_caps.xy;
  v_colour = a_colour;
  float z = end == 0 ? n0.z : n1.z;
  gl_Position = vec4(s / u_viewport * 2.0 - 1.0, z, 1.0);
}
