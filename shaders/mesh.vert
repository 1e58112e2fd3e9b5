#version 330 core
#ifdef TEXTURED
// One vertex per triangle corner (a texture's seams split vertices): its
// slot, which reads the per-slot buffers the untextured draw uses as its
// attributes (as buffer textures), and its texture coordinates.
layout(location = 0) in uint a_slot;
layout(location = 1) in vec2 a_uv;
uniform samplerBuffer u_positions;  // 3 floats per slot (R32F)
uniform isamplerBuffer u_normals;   // packed per slot (R32I): x, y, z in 10 bits each
uniform samplerBuffer u_colors;     // RGBA8 per slot
uniform samplerBuffer u_highlights; // R8 per slot
#else
// Per-vertex data: float positions, normals packed 10 bits a component,
// colours as RGBA8 and the highlight as a byte, all normalised to floats by
// GL (see renderer.cpp).
layout(location = 0) in vec3 a_position;
layout(location = 1) in vec3 a_normal;
layout(location = 2) in vec3 a_color;
layout(location = 3) in float a_highlight;
#endif

uniform mat4 u_view;
uniform mat4 u_proj;

out VS_OUT {
  vec3 view_pos;
  vec3 view_normal;
  vec3 color;
  float highlight;
#ifdef TEXTURED
  vec2 uv;
#endif
} vs_out;

void main() {
#ifdef TEXTURED
  int s = 3 * int(a_slot);
  vec3 a_position = vec3(texelFetch(u_positions, s).r, texelFetch(u_positions, s + 1).r,
                         texelFetch(u_positions, s + 2).r);
  // As GL 4.2 and later (and Mesa) unpack GL_INT_2_10_10_10_REV for the
  // untextured draw: signed, / 511, at least -1.
  int p = texelFetch(u_normals, int(a_slot)).r;
  vec3 a_normal = max(vec3((p << 22) >> 22, (p << 12) >> 22, (p << 2) >> 22) / 511.0, -1.0);
  vec3 a_color = texelFetch(u_colors, int(a_slot)).rgb;
  float a_highlight = texelFetch(u_highlights, int(a_slot)).r;
  vs_out.uv = a_uv;
#endif
  vec4 vp = u_view * vec4(a_position, 1.0);
  vs_out.view_pos = vp.xyz;
  // The model matrix is the identity, so the view's rotation part transforms normals.
  vs_out.view_normal = mat3(u_view) * a_normal;
  vs_out.color = a_color;
  vs_out.highlight = a_highlight;
  gl_Position = u_proj * vp;
}
