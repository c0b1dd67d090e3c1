// Pan geometry, given in pan coordinates (origin C, z along n) and placed by
// the pan's pose (model.md M1): u_model = [Q C; 0 1]. Included by mesh.vert,
// bottom.vert and glass.vert (the include is resolved when the shaders are
// embedded).
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec4 u_clip;  // the cut-away's plane (lab frame), used while GL_CLIP_DISTANCE0 is on

// Places the vertex (gl_Position and the distance to the cut-away's plane)
// and returns its view-space position.
vec4 placePanVertex() {
  vec4 lab = u_model * vec4(a_pos, 1.0);
  gl_ClipDistance[0] = dot(u_clip, lab);
  vec4 view_pos = u_view * lab;
  gl_Position = u_proj * view_pos;
  return view_pos;
}

// The vertex normal in view space (not normalized).
vec3 panViewNormal() { return mat3(u_view) * (mat3(u_model) * a_normal); }
