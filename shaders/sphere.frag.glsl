#version 330 core
// Sphere impostor: ray cast against the exact sphere, shaded (Blinn-Phong
// with a hemisphere ambient). Two passes share this shader:
//   u_pass 0 (core): the pixels fully inside the silhouette, opaque, depth
//     written; front to back, so hidden fragments die before shading;
//   u_pass 1 (fringe): the one-pixel band across the silhouette, blended with
//     an analytic coverage over whatever lies behind (already drawn by the
//     core pass), depth tested (GL_LESS: the sphere's own core rejects), not
//     written.
in vec3 v_pos;
flat in vec3 v_centre;
flat in float v_radius;
flat in vec3 v_colour;

uniform int u_ortho;
uniform int u_pass;
uniform float u_pixel;      // perspective: pixel size per unit distance; ortho: pixel size [m]
uniform vec3 u_light;       // view space, towards the key light
uniform vec3 u_up_view;     // lab +z in view space (hemisphere ambient)

layout(location = 0) out vec4 o_colour;

// Gamma 2 instead of 2.2: pow() costs llvmpipe ~4 ms per megapixel, sqrt
// is nearly free.
vec3 toLinear(vec3 c) { return c * c; }
vec3 toSrgb(vec3 c) { return sqrt(clamp(c, 0.0, 1.0)); }

void main() {
  vec3 ro, rd;
  if (u_ortho != 0) {
    ro = vec3(v_pos.xy, 0.0);
    rd = vec3(0.0, 0.0, -1.0);
  } else {
    ro = vec3(0.0);
    rd = normalize(v_pos);
  }
  vec3 oc = v_centre - ro;
  float b = dot(oc, rd);                     // ray parameter of the closest approach
  float h2 = max(dot(oc, oc) - b * b, 0.0);  // squared distance of the ray from the centre
  float px = u_ortho != 0 ? u_pixel : u_pixel * b;  // pixel footprint at the sphere
  float inner = max(v_radius - 0.5 * px, 0.0), outer = v_radius + 0.5 * px;
  float coverage = 1.0;
  if (u_pass == 7) discard;
  if (u_pass == 0) {
    if (h2 > inner * inner) discard;
  } else {
    if (h2 >= outer * outer || h2 <= inner * inner) discard;
    coverage = clamp((v_radius - sqrt(h2)) / px + 0.5, 0.0, 1.0);
  }

  float hr2 = min(h2, v_radius * v_radius);
  float t = b - sqrt(v_radius * v_radius - hr2);
  vec3 n = normalize(ro + t * rd - v_centre);

  vec3 base = toLinear(v_colour);
  vec3 view = -rd;
  float ndl = max(dot(n, u_light), 0.0);
  float hemi = 0.5 + 0.5 * dot(n, u_up_view);
  vec3 ambient = mix(vec3(0.20, 0.19, 0.18), vec3(0.50, 0.52, 0.56), hemi);
  vec3 halfway = normalize(u_light + view);
  float s = max(dot(n, halfway), 0.0);
  s *= s; s *= s; s *= s; s *= s; s *= s; s *= s;  // ^64, cheaper than pow
  // Slight darkening towards the silhouette separates touching spheres.
  float rim = mix(0.72, 1.0, smoothstep(0.0, 0.6, dot(n, view)));
  vec3 c = base * (ambient + 0.80 * ndl) * rim + vec3(0.30) * s * step(0.0, ndl);
  o_colour = vec4(toSrgb(c), coverage);
}
