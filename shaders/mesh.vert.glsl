#version 330 core
// The pan's bottom, base band and lid, shaded per fragment.
#include "pan_vertex.glsl"

out vec3 v_view_pos;
out vec3 v_view_normal;
out vec3 v_pan_pos;

void main() {
  v_view_pos = placePanVertex().xyz;
  v_view_normal = panViewNormal();
  v_pan_pos = a_pos;
}
