#version 330 core
// Soft vertical gradient (Renderer::backgroundAt gives the same colours).
uniform vec3 u_top;
uniform vec3 u_bottom;
uniform float u_height;
layout(location = 0) out vec4 o_colour;
void main() {
  float t = gl_FragCoord.y / u_height;  // 0 at the bottom edge, 1 at the top
  o_colour = vec4(mix(u_bottom, u_top, t), 1.0);
}
