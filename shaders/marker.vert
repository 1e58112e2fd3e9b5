#version 330 core
// The picked centre: a round point sprite drawn on top of the mesh.
layout(location = 0) in vec3 a_position;
uniform mat4 u_view;
uniform mat4 u_proj;
uniform float u_point_size;
void main() {
  gl_Position = u_proj * u_view * vec4(a_position, 1.0);
  gl_PointSize = u_point_size;
}
