#version 330 core
// One LOD corner: position, smooth normal, colour, atlas UV, and per face (the same on its
// three corners) the atlas tangent and the geometric normal; and the corner's tangent frame
// of an input normal map (xyz, handedness w; zero without one).
layout(location = 0) in vec3 position;
layout(location = 1) in vec3 normal;
layout(location = 2) in vec3 color;
layout(location = 3) in vec2 uv;
layout(location = 4) in vec3 tangent;
layout(location = 5) in vec3 face_normal;
layout(location = 6) in vec4 map_tangent;
uniform mat4 view_projection;
out vec3 v_world;
out vec3 v_normal;
out vec3 v_color;
out vec2 v_uv;
flat out vec3 v_tangent;
flat out vec3 v_face_normal;
out vec4 v_map_tangent;
void main() {
  v_world = position;
  v_normal = normal;
  v_color = color;
  v_uv = uv;
  v_tangent = tangent;
  v_face_normal = face_normal;
  v_map_tangent = map_tangent;
  gl_Position = view_projection * vec4(position, 1.0);
}
