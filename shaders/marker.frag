#version 330 core
uniform vec3 u_color;
out vec4 frag_color;
void main() {
  vec2 d = gl_PointCoord * 2.0 - 1.0;
  float r = dot(d, d);
  if (r > 1.0) discard;
  // Dark rim so the marker shows on any surface colour.
  vec3 c = r > 0.55 ? vec3(0.05) : u_color;
  frag_color = vec4(c, 1.0);
}
