#version 330 core
// Pan geometry, given in pan coordinates (origin C, z along n) and placed by
// the pan's pose (model.md M1): u_model = [Q C; 0 1].
layout(location = 0) in vec3 a_pos;
layout(location = 1) in vec3 a_normal;

uniform mat4 u_model;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform vec4 u_clip;  // the cut-away's plane (lab frame), used while GL_CLIP_DISTANCE0 is on

out vec3 v_view_pos;
out vec3 v_view_normal;
out vec3 v_pan_pos;

void main() {
  vec4 lab = u_model * vec4(a_pos, 1.0);
  gl_ClipDistance[0] = dot(u_clip, lab);
  vec4 view = u_view * lab;
  v_view_pos = view.xyz;
  v_view_normal = mat3(u_view) * (mat3(u_model) * a_normal);
  v_pan_pos = a_pos;
  gl_Position = u_proj * view;
}
