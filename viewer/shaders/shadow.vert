#version 330 core
// The shadow map's depth pass: a LOD corner seen from the light (view_renderer.cpp).
layout(location = 0) in vec3 position;
uniform mat4 light_projection;
void main() { gl_Position = light_projection * vec4(position, 1.0); }
