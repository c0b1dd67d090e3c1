#version 330 core
// The pan bottom: its position in pan coordinates is all bottom.frag.glsl
// needs (the bottom is flat, so its lighting is one colour per frame).
#include "pan_vertex.glsl"

out vec2 v_pan_pos;

void main() {
  placePanVertex();
  v_pan_pos = a_pos.xy;
}
