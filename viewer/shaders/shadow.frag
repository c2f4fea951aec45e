#version 330 core
// The shadow map's depth pass writes depth only.
void main() {}
