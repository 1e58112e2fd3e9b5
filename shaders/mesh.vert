#version 330 core
// Per-vertex data: float positions and normals, colours as RGBA8 and the
// highlight as a byte, both normalised to floats by GL (see renderer.cpp).
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in float a_highlight;

uniform mat4 u_view;
uniform mat4 u_proj;

out VS_OUT {
  vec3 view_pos;
  vec3 view_normal;
  vec3 color;
  float highlight;
} vs_out;

void main() {
  vec4 vp = u_view * vec4(a_position, 1.0);
  vs_out.view_pos = vp.xyz;
  // The model matrix is the identity, so the view's rotation part transforms normals.
  vs_out.view_normal = mat3(u_view) * a_normal;
  vs_out.color = a_color;
  vs_out.highlight = a_highlight;
  gl_Position = u_proj * vp;
}
