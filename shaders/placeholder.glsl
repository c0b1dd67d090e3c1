#version 450 core
// placeholder so the shader embedding has an input
void main() {}
