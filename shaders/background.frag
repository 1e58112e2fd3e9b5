#version 330 core
in vec2 v_uv;
uniform vec3 u_top;
uniform vec3 u_bottom;
out vec4 frag_color;
void main() {
  // Vertical gradient with a faint vignette toward the corners.
  vec3 c = mix(u_bottom, u_top, smoothstep(0.0, 1.0, v_uv.y));
  float r = length(v_uv - vec2(0.5, 0.55));
  c *= 1.0 - 0.25 * smoothstep(0.4, 0.9, r);
  frag_color = vec4(c, 1.0);
}
