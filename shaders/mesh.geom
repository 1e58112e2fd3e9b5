#version 330 core
// Adds what needs the whole triangle: the face normal (flat shading) and the
// screen-space distance to each edge (single-pass wireframe, no z-fighting).
layout(triangles) in;
layout(triangle_strip, max_vertices = 3) out;

uniform vec2 u_viewport_size;

in VS_OUT {
  vec3 view_pos;
  vec3 view_normal;
  vec3 color;
  float highlight;
} gs_in[];

out GS_OUT {
  vec3 view_pos;
  vec3 view_normal;
  vec3 color;
  float highlight;
  flat vec3 face_normal;
  noperspective vec3 edge_dist;
} gs_out;

vec2 to_screen(vec4 clip) { return (clip.xy / clip.w) * 0.5 * u_viewport_size; }

void main() {
  vec3 fn = normalize(cross(gs_in[1].view_pos - gs_in[0].view_pos,
                            gs_in[2].view_pos - gs_in[0].view_pos));
  vec2 p0 = to_screen(gl_in[0].gl_Position);
  vec2 p1 = to_screen(gl_in[1].gl_Position);
  vec2 p2 = to_screen(gl_in[2].gl_Position);
  // Height of the triangle over each edge, in pixels.
  float area = abs((p1.x - p0.x) * (p2.y - p0.y) - (p2.x - p0.x) * (p1.y - p0.y));
  float h0 = area / max(length(p2 - p1), 1e-6);
  float h1 = area / max(length(p2 - p0), 1e-6);
  float h2 = area / max(length(p1 - p0), 1e-6);
  vec3 dists[3] = vec3[3](vec3(h0, 0, 0), vec3(0, h1, 0), vec3(0, 0, h2));
  for (int i = 0; i < 3; ++i) {
    gs_out.view_pos = gs_in[i].view_pos;
    gs_out.view_normal = gs_in[i].view_normal;
    gs_out.color = gs_in[i].color;
    gs_out.highlight = gs_in[i].highlight;
    gs_out.face_normal = fn;
    gs_out.edge_dist = dists[i];
    gl_Position = gl_in[i].gl_Position;
    EmitVertex();
  }
  EndPrimitive();
}
