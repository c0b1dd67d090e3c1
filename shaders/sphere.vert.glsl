#version 330 core
// Sphere impostor: one point sprite per sphere (u_quads = 0), or, where a
// sprite cannot be used (see Renderer::drawSpheres), the same window-aligned
// square as four vertices carrying the same sphere and a corner number, drawn
// as two indexed triangles (not instanced: llvmpipe runs an instanced draw as
// one pipeline pass per instance, ~10 us each). The square holds the
// sphere's silhouette plus the half pixel of the analytic edge. A sprite
// is one primitive: llvmpipe sets it up once and shades the 4x4 blocks along
// a quad's diagonal once instead of once per triangle.
//
// The sphere is shaded in the plane through its centre perpendicular to the
// line of sight, where the tangent cone (half angle asin(r/d)) cuts the
// circle of radius s = r d / sqrt(d^2 - r^2) that projects to the
// silhouette, as seen along its own line of sight (its ~1 degree extent
// makes that exact to ~r/d): the fragment shader maps its window position to
// the coordinate q in that plane (units of s) through the projection's
// linear part at the centre, and gets the lighting vectors in the sphere's
// frame (u, v across the line of sight, w towards the eye), so that it needs
// no ray cast, only a square root per fragment.
//
// The whole square gets the depth of the sphere's centre (no gl_FragDepth,
// which would cost a late depth test per fragment). The spheres are ordered
// among themselves by drawing them back to front; the centre depth orders
// them against the pan drawn afterwards: the wall behind a sphere is farther
// than its centre, the rim of the near wall nearer.
layout(location = 0) in vec4 a_sphere;  // lab centre (xyz) and radius (w)
layout(location = 1) in vec4 a_colour;  // sRGB colour (rgb), square corner 0..3 (a * 255)

uniform mat4 u_view;
uniform mat4 u_proj;
uniform int u_ortho;      // 1: orthographic projection
uniform int u_quads;      // 1: four corners per sphere, 0: a point sprite
uniform float u_pixel;    // perspective: pixel size per unit distance; ortho: pixel size [m]
uniform vec2 u_viewport;  // width, height in pixels
uniform float u_margin;   // pixels around the kept ellipse (see Renderer::drawSpheres)
uniform vec3 u_light;     // view space, towards the key light
uniform vec3 u_up_view;   // lab +z in view space (hemisphere ambient)

flat out vec2 v_centre;      // the sphere's centre, window pixels
flat out mat2 v_to_q;        // window offset (pixels) -> q (units of s)
flat out float v_edge;       // s / pixel size: coverage slope
flat out vec3 v_colour;      // linear (gamma 2)
flat out vec3 v_light;       // u_light in the sphere's frame (u, v, w)
flat out vec3 v_up;          // u_up_view in the sphere's frame
flat out vec3 v_halfway;     // Blinn-Phong half vector in the sphere's frame

const vec2 kCorners[4] = vec2[4](vec2(-1.0, -1.0), vec2(1.0, -1.0), vec2(-1.0, 1.0), vec2(1.0, 1.0));

vec2 toWindow(vec3 view_pos) {
  vec4 clip = u_proj * vec4(view_pos, 1.0);
  return (clip.xy / clip.w * 0.5 + 0.5) * u_viewport;
}

void main() {
  vec3 c = (u_view * vec4(a_sphere.xyz, 1.0)).xyz;
  float r = a_sphere.w;
  vec3 u, v, w;
  float s, px;
  if (u_ortho != 0) {
    u = vec3(1.0, 0.0, 0.0);
    v = vec3(0.0, 1.0, 0.0);
    w = vec3(0.0, 0.0, 1.0);
    s = r;
    px = u_pixel;
  } else {
    float d = length(c);
    w = -c / max(d, 1e-12);
    u = normalize(cross(abs(w.y) < 0.99 ? vec3(0.0, 1.0, 0.0) : vec3(1.0, 0.0, 0.0), w));
    v = cross(w, u);
    s = r * d / sqrt(max(d * d - r * r, 1e-12 * d * d));
    px = u_pixel * d;
  }
  float extent = 1.0 + px / s;  // the silhouette plus a pixel, units of s
  // Window pixels per unit of q along u and v, across the sphere.
  vec3 eu = (extent * s) * u, ev = (extent * s) * v;
  vec2 px_u = (toWindow(c + eu) - toWindow(c - eu)) / (2.0 * extent);
  vec2 px_v = (toWindow(c + ev) - toWindow(c - ev)) / (2.0 * extent);
  v_to_q = inverse(mat2(px_u, px_v));
  v_centre = toWindow(c);
  v_edge = s / px;
  // The square bounds the ellipse of the pixels sphere.frag.glsl keeps,
  // |q| < 1 + 0.5 / v_edge (the silhouette and half a pixel): its half
  // widths are that radius times the rows of (px_u px_v), plus u_margin.
  float half_side =
      (1.0 + 0.5 / v_edge) * max(length(vec2(px_u.x, px_v.x)), length(vec2(px_u.y, px_v.y))) +
      u_margin;
  v_colour = a_colour.rgb * a_colour.rgb;
  mat3 to_local = transpose(mat3(u, v, w));
  v_light = to_local * u_light;
  v_up = to_local * u_up_view;
  v_halfway = normalize(v_light + vec3(0.0, 0.0, 1.0));
  vec4 centre_clip = u_proj * vec4(c, 1.0);
  if (u_quads != 0) {
    vec2 corner = kCorners[int(a_colour.a * 255.0 + 0.5) & 3];
    vec2 offset = corner * half_side * 2.0 / u_viewport;  // NDC, constant depth
    gl_Position = centre_clip + vec4(offset * centre_clip.w, 0.0, 0.0);
  } else {
    gl_PointSize = 2.0 * half_side;
    gl_Position = centre_clip;
  }
}
