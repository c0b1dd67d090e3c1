#version 330 core
// Sphere impostor (see sphere.vert.glsl): the normal from the coordinate q
// of the fragment in the sphere's plane, Blinn-Phong with a hemisphere ambient, and an analytic edge
// coverage (1 inside, 0 outside, linear over the pixel across the
// silhouette) as alpha; spheres are drawn back to front and blended.
flat in vec2 v_centre;  // the sphere's centre, window pixels
flat in mat2 v_to_q;    // window offset (pixels) -> q (units of s)
flat in float v_edge;
flat in vec3 v_colour;
flat in vec3 v_light;
flat in vec3 v_up;
flat in vec3 v_halfway;

layout(location = 0) out vec4 o_colour;

void main() {
  vec2 q_plane = v_to_q * (gl_FragCoord.xy - v_centre);
  float q2 = dot(q_plane, q_plane);
  float outer = 1.0 + 0.5 / v_edge;
  if (q2 >= outer * outer) discard;
  float q = sqrt(q2);
  float coverage = clamp((1.0 - q) * v_edge + 0.5, 0.0, 1.0);
  // Normal in the sphere's frame (w towards the eye); at the silhouette and
  // in the half-pixel beyond it, the rim normal.
  vec3 n = q2 < 1.0 ? vec3(q_plane, sqrt(1.0 - q2)) : vec3(q_plane / q, 0.0);

  float ndl = max(dot(n, v_light), 0.0);
  float hemi = 0.5 + 0.5 * dot(n, v_up);
  vec3 ambient = mix(vec3(0.20, 0.19, 0.18), vec3(0.50, 0.52, 0.56), hemi);
  float s = max(dot(n, v_halfway), 0.0);
  s *= s; s *= s; s *= s; s *= s; s *= s; s *= s;  // ^64, cheaper than pow
  // Slight darkening towards the silhouette separates touching spheres.
  float rim = 0.72 + 0.28 * clamp(n.z * (1.0 / 0.6), 0.0, 1.0);
  vec3 c = v_colour * (ambient + 0.80 * ndl) * rim + vec3(0.30) * s;
  // Gamma 2 instead of 2.2 (colours are squared in the vertex shader): pow()
  // costs llvmpipe ~4 ms per megapixel, sqrt is nearly free.
  o_colour = vec4(sqrt(clamp(c, 0.0, 1.0)), coverage);
}
