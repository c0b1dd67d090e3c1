#version 330 core
// Sphere impostor: a camera-facing polygon per sphere around its silhouette
// (plus a 1-pixel margin for the analytic edge), its vertices all carrying
// the same sphere and a corner number, drawn as indexed triangles (not
// instancing, which llvmpipe runs as one pipeline pass per instance, ~10 us
// each). u_shape: 0 a quad (4 corners), 1 an octagon around the core (8),
// 2 an octagonal ring around the edge band only (16: outer, inner, ...), so
// that big spheres rasterize fewer pixels in each pass.
//
// The whole polygon gets the depth of the sphere's centre (no gl_FragDepth:
// llvmpipe then rejects hidden fragments before shading them, and spheres
// are drawn front to back). For equal, non-overlapping spheres this orders
// them as a painter would, and it puts them correctly against the pan: the
// bottom under a resting sphere and the wall behind it are farther than its
// centre, the near rim is nearer.
layout(location = 0) in vec4 a_sphere;  // lab centre (xyz) and radius (w)
layout(location = 1) in vec4 a_colour;  // sRGB colour (rgb), quad corner 0..3 (a * 255)

uniform mat4 u_view;
uniform mat4 u_proj;
uniform int u_ortho;      // 1: orthographic projection
uniform float u_pixel;    // perspective: pixel size per unit distance; ortho: pixel size [m]
uniform int u_shape;      // 0 quad, 1 octagon, 2 ring

out vec3 v_pos;           // view-space point on the quad
flat out vec3 v_centre;   // view-space sphere centre
flat out float v_radius;
flat out vec3 v_colour;

invariant gl_Position;

const vec2 kCorners[4] = vec2[4](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));

void main() {
  int corner = int(a_colour.a * 255.0 + 0.5);
  vec3 c = (u_view * vec4(a_sphere.xyz, 1.0)).xyz;
  float r = a_sphere.w;
  // Silhouette radius s and pixel size px in the polygon's plane: the plane
  // through the centre perpendicular to the line of sight (perspective: the
  // tangent cone, half angle asin(r/d), meets it in a circle of radius
  // r d / sqrt(d^2 - r^2)), or the view plane (orthographic).
  vec3 u, v;
  float s, px;
  if (u_ortho != 0) {
    u = vec3(1.0, 0.0, 0.0);
    v = vec3(0.0, 1.0, 0.0);
    s = r;
    px = u_pixel;
  } else {
    float d = length(c);
    vec3 w = c / max(d, 1e-12);
    u = normalize(cross(w, abs(w.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0)));
    v = cross(u, w);
    s = r * d / sqrt(max(d * d - r * r, 1e-12 * d * d));
    px = u_pixel * d;
  }
  vec2 q;
  const float kSec = 1.0823922;  // 1 / cos(pi / 8): octagon around a circle
  if (u_shape == 0) {
    q = kCorners[corner & 3] * (s + px);
  } else if (u_shape == 1) {
    float a = float(corner) * 0.78539816;
    q = vec2(cos(a), sin(a)) * (s * kSec);
  } else {
    float a = float(corner / 2) * 0.78539816;
    float radius = (corner % 2 == 0) ? (s + px) * kSec : max(s - px, 0.0);
    q = vec2(cos(a), sin(a)) * radius;
  }
  vec3 p = c + q.x * u + q.y * v;
  v_pos = p;
  v_centre = c;
  v_radius = r;
  v_colour = a_colour.rgb;
  vec4 clip = u_proj * vec4(p, 1.0);
  vec4 centre_clip = u_proj * vec4(c, 1.0);
  clip.z = centre_clip.z / centre_clip.w * clip.w;  // constant depth over the polygon
  gl_Position = clip;
}
