#version 330 core
// See glass.vert.glsl.
in vec4 v_colour;
layout(location = 0) out vec4 o_colour;
void main() { o_colour = v_colour; }
