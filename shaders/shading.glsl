// Shading shared by the pan's shaders (included by mesh.frag and glass.vert;
// the include is resolved when the shaders are embedded).

// Gamma 2 instead of 2.2: pow() costs llvmpipe ~4 ms per megapixel, sqrt
// is nearly free.
vec3 toLinear(vec3 c) { return c * c; }
vec3 toSrgb(vec3 c) { return sqrt(clamp(c, 0.0, 1.0)); }

// The lit wall, base band and lid (linear colour): Blinn-Phong with a
// hemisphere ambient. n: unit normal on the eye's side; view: unit vector
// towards the eye; light, up_view: the key light and lab +z (view space).
vec3 litPan(vec3 n, vec3 view, vec3 base, vec3 light, vec3 up_view) {
  float ndl = max(dot(n, light), 0.0);
  float hemi = 0.5 + 0.5 * dot(n, up_view);
  vec3 ambient = mix(vec3(0.30, 0.29, 0.28), vec3(0.55, 0.57, 0.60), hemi);
  vec3 halfway = normalize(light + view);
  float s2 = max(dot(n, halfway), 0.0);
  s2 *= s2; s2 *= s2; s2 *= s2; s2 *= s2; s2 *= s2;  // ^32, cheaper than pow
  float spec = s2 * step(0.0, ndl);
  return base * (ambient + 0.65 * ndl) + vec3(0.25) * spec;
}

// Glass opacity: stronger where seen from inside (nv = dot(outward normal,
// view) < 0: the far half of the wall) and at grazing angles.
float glassAlpha(float nv, float alpha_inside, float alpha_outside) {
  float grazing = 1.0 - abs(nv);
  float g2 = grazing * grazing;
  return clamp((nv < 0.0 ? alpha_inside : alpha_outside) + 0.35 * g2 * g2, 0.0, 1.0);
}
