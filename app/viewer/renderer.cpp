#include "renderer.h"

#include "render_arrays.h"
#include "shader_sources.h"

#include <glm/gtc/type_ptr.hpp>

#include <cstdio>
#include <cstring>

namespace bmd::viewer {

namespace {

GLuint compile(GLenum type, std::string_view name, std::string_view defines, std::string& error) {
  std::string_view raw = shader_source(name);
  if (raw.empty()) {
    error = "shader not embedded: " + std::string(name);
    return 0;
  }
  // Defines go right after the #version line.
  std::string src(raw);
  std::size_t eol = src.find('\n');
  src.insert(eol == std::string::npos ? src.size() : eol + 1, defines);
  GLuint sh = glCreateShader(type);
  const char* p = src.data();
  GLint len = GLint(src.size());
  glShaderSource(sh, 1, &p, &len);
  glCompileShader(sh);
  GLint ok = 0;
  glGetShaderiv(sh, GL_COMPILE_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetShaderInfoLog(sh, sizeof log, nullptr, log);
    error = std::string(name) + ": " + log;
    glDeleteShader(sh);
    return 0;
  }
  return sh;
}

GLuint link(std::initializer_list<std::pair<GLenum, std::string_view>> stages, std::string& error,
            std::string_view defines = {}) {
  GLuint prog = glCreateProgram();
  std::vector<GLuint> shaders;
  for (auto& [type, name] : stages) {
    GLuint sh = compile(type, name, defines, error);
    if (!sh) {
      for (GLuint s : shaders) glDeleteShader(s);
      glDeleteProgram(prog);
      return 0;
    }
    glAttachShader(prog, sh);
    shaders.push_back(sh);
  }
  glLinkProgram(prog);
  for (GLuint s : shaders) glDeleteShader(s);
  GLint ok = 0;
  glGetProgramiv(prog, GL_LINK_STATUS, &ok);
  if (!ok) {
    char log[4096];
    glGetProgramInfoLog(prog, sizeof log, nullptr, log);
    error = std::string("link: ") + log;
    glDeleteProgram(prog);
    return 0;
  }
  return prog;
}

GLint loc(GLuint prog, const char* name) { return glGetUniformLocation(prog, name); }

}  // namespace

Renderer::~Renderer() {
  // The GL context may already be gone at exit; only delete what we made.
  if (!mesh_prog_) return;
  for (auto& m : meshes_) {
    GLuint bufs[3] = {m.pos, m.nrm, m.col};
    glDeleteBuffers(3, bufs);
    glDeleteVertexArrays(1, &m.vao);
  }
  glDeleteBuffers(1, &hl_);
  glDeleteBuffers(1, &ebo_);
  glDeleteBuffers(1, &proxy_ebo_);
  glDeleteBuffers(1, &marker_vbo_);
  glDeleteVertexArrays(1, &marker_vao_);
  glDeleteBuffers(1, &marks_vbo_);
  glDeleteVertexArrays(1, &marks_vao_);
  glDeleteVertexArrays(1, &empty_vao_);
  set_texture(nullptr);
  glDeleteBuffers(1, &tex_slot_vbo_);
  glDeleteBuffers(1, &tex_uv_vbo_);
  glDeleteVertexArrays(1, &tex_vao_);
  glDeleteTextures(GLsizei(tex_buffers_.size()), tex_buffers_.data());
  glDeleteProgram(tex_prog_);
  glDeleteProgram(mesh_prog_);
  glDeleteProgram(wire_prog_);
  glDeleteProgram(bg_prog_);
  glDeleteProgram(marker_prog_);
  release_offscreen();
  release_scene_cache();
}

bool Renderer::init(std::string& error) {
  mesh_prog_ = link({{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "mesh.frag"}}, error);
  wire_prog_ = link({{GL_VERTEX_SHADER, "mesh.vert"}, {GL_GEOMETRY_SHADER, "mesh.geom"},
                     {GL_FRAGMENT_SHADER, "mesh.frag"}}, error, "#define WITH_GEOMETRY 1\n");
  bg_prog_ = link({{GL_VERTEX_SHADER, "background.vert"}, {GL_FRAGMENT_SHADER, "background.frag"}}, error);
  marker_prog_ = link({{GL_VERTEX_SHADER, "marker.vert"}, {GL_FRAGMENT_SHADER, "marker.frag"}}, error);
  tex_prog_ = link({{GL_VERTEX_SHADER, "mesh.vert"}, {GL_FRAGMENT_SHADER, "mesh.frag"}}, error, "#define TEXTURED 1\n");
  if (!mesh_prog_ || !wire_prog_ || !bg_prog_ || !marker_prog_ || !tex_prog_) return false;
  glGenVertexArrays(1, &tex_vao_);
  glGenBuffers(1, &tex_slot_vbo_);
  glGenBuffers(1, &tex_uv_vbo_);
  glGenTextures(GLsizei(tex_buffers_.size()), tex_buffers_.data());
  glBindVertexArray(tex_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, tex_slot_vbo_);
  glEnableVertexAttribArray(0);
  glVertexAttribIPointer(0, 1, GL_UNSIGNED_INT, 0, nullptr);
  glBindBuffer(GL_ARRAY_BUFFER, tex_uv_vbo_);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 2, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindVertexArray(0);

  glGenVertexArrays(1, &empty_vao_);
  glGenBuffers(1, &ebo_);
  glGenBuffers(1, &proxy_ebo_);
  // One highlight buffer for both views (they always show the same one).
  glGenBuffers(1, &hl_);
  for (std::size_t s = 0; s < meshes_.size(); ++s) {
    MeshGpu& m = meshes_[s];
    glGenVertexArrays(1, &m.vao);
    GLuint bufs[3];
    glGenBuffers(3, bufs);
    m.pos = bufs[0];
    m.nrm = bufs[1];
    m.col = bufs[2];
    bind_geometry(PaneId(s), PaneId(s));
    glBindVertexArray(m.vao);
    // Colours as RGBA8 and the highlight as one byte, normalised: the shader
    // still reads floats, the buffers hold 5 bytes per vertex instead of 16.
    glBindBuffer(GL_ARRAY_BUFFER, m.col);
    glEnableVertexAttribArray(2);
    glVertexAttribPointer(2, 4, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
    glBindBuffer(GL_ARRAY_BUFFER, hl_);
    glEnableVertexAttribArray(3);
    glVertexAttribPointer(3, 1, GL_UNSIGNED_BYTE, GL_TRUE, 0, nullptr);
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  }
  glGenVertexArrays(1, &marker_vao_);
  glGenBuffers(1, &marker_vbo_);
  glBindVertexArray(marker_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, marker_vbo_);
  glBufferData(GL_ARRAY_BUFFER, 6 * sizeof(float), nullptr, GL_DYNAMIC_DRAW);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glGenVertexArrays(1, &marks_vao_);
  glGenBuffers(1, &marks_vbo_);
  glBindVertexArray(marks_vao_);
  glBindBuffer(GL_ARRAY_BUFFER, marks_vbo_);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  glBindVertexArray(0);
  return true;
}

void Renderer::set_topology(const MeshTopology& topology) {
  const std::size_t nv = topology.order.size();
  n_vertices_ = nv;
  const std::vector<std::uint32_t> indices = plain_indices(topology);
  set_draw_indices(indices, {});
  // Sensible defaults until the caller uploads real data.
  std::vector<std::uint8_t> zeros(nv, 0), grey(nv * 4, 204);
  upload(hl_, std::span<const std::uint8_t>(zeros), 1);
  for (int s = 0; s < 2; ++s) upload(meshes_[s].col, std::span<const std::uint8_t>(grey), 4);
}

void Renderer::set_draw_indices(std::span<const std::uint32_t> full, std::span<const std::uint32_t> proxy) {
  glBindVertexArray(0);
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, ebo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(full.size() * sizeof(std::uint32_t)), full.data(), GL_STATIC_DRAW);
  store_bytes_[ebo_] = full.size() * sizeof(std::uint32_t);
  store_bytes_[proxy_ebo_] = proxy.size() * sizeof(std::uint32_t);
  index_count_ = GLsizei(full.size());
  glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, proxy_ebo_);
  glBufferData(GL_ELEMENT_ARRAY_BUFFER, GLsizeiptr(proxy.size() * sizeof(std::uint32_t)),
               proxy.empty() ? nullptr : proxy.data(), GL_STATIC_DRAW);
  proxy_count_ = GLsizei(proxy.size());
}

template <class T>
bool Renderer::upload(GLuint buffer, std::span<const T> data, int components) {
  const std::size_t n = n_vertices_, c = std::size_t(components);
  if (data.size() != n * c) {  // a caller's bug, not the user's data: say so and keep the buffer
    std::fprintf(stderr, "bmd-studio: internal: %zu values for %zu vertices x %zu not uploaded\n", data.size(), n, c);
    return false;
  }
  glBindBuffer(GL_ARRAY_BUFFER, buffer);
  const auto bytes = GLsizeiptr(data.size() * sizeof(T));
  GLint have = 0;
  glGetBufferParameteriv(GL_ARRAY_BUFFER, GL_BUFFER_SIZE, &have);
  // Same size: overwrite in place rather than reallocate the store.
  if (have == bytes)
    glBufferSubData(GL_ARRAY_BUFFER, 0, bytes, data.data());
  else
    glBufferData(GL_ARRAY_BUFFER, bytes, data.data(), GL_DYNAMIC_DRAW);
  store_bytes_[buffer] = std::size_t(bytes);
  return true;
}

std::vector<BufferBytes> Renderer::buffers() const {
  auto at = [&](GLuint b) {
    auto it = store_bytes_.find(b);
    return it == store_bytes_.end() ? std::size_t(0) : it->second;
  };
  std::vector<BufferBytes> out;
  const char* names[2] = {"a", "b"};
  for (int s = 0; s < 2; ++s) {
    const MeshGpu& m = meshes_[std::size_t(s)];
    const std::string n = names[s];
    out.push_back({"gl_pane_" + n + "_geometry", at(m.pos) + at(m.nrm)});
    out.push_back({"gl_pane_" + n + "_colours", at(m.col)});
  }
  out.push_back({"gl_highlight", at(hl_)});
  out.push_back({"gl_texture", tex_bytes_});
  out.push_back({"gl_draw_order_and_proxy", at(ebo_) + at(proxy_ebo_)});
  return out;
}

void Renderer::bind_geometry(PaneId s, PaneId from) {
  glBindVertexArray(meshes_[int(s)].vao);
  glBindBuffer(GL_ARRAY_BUFFER, meshes_[int(from)].pos);
  glEnableVertexAttribArray(0);
  glVertexAttribPointer(0, 3, GL_FLOAT, GL_FALSE, 0, nullptr);
  // Normals packed 10 bits a component (pack_normal), normalised by GL.
  glBindBuffer(GL_ARRAY_BUFFER, meshes_[int(from)].nrm);
  glEnableVertexAttribArray(1);
  glVertexAttribPointer(1, 4, GL_INT_2_10_10_10_REV, GL_TRUE, 0, nullptr);
  glBindVertexArray(0);
  shares_[int(s)] = s != from;
}

void Renderer::upload_geometry(PaneId s, std::span<const float> positions, std::span<const std::uint32_t> normals) {
  if (shares_[int(s)]) bind_geometry(s, s);
  upload(meshes_[int(s)].pos, positions, 3);
  upload(meshes_[int(s)].nrm, normals, 1);
}

void Renderer::share_geometry(PaneId s, PaneId with) {
  if (s == with || shares_[int(s)]) return;
  bind_geometry(s, with);
  // The slot's own stores are freed (llvmpipe keeps them in process memory).
  for (GLuint b : {meshes_[int(s)].pos, meshes_[int(s)].nrm}) {
    glBindBuffer(GL_ARRAY_BUFFER, b);
    glBufferData(GL_ARRAY_BUFFER, 0, nullptr, GL_DYNAMIC_DRAW);
    store_bytes_[b] = 0;
  }
}

bool Renderer::upload_colors(PaneId s, std::span<const std::uint8_t> rgba) { return upload(meshes_[int(s)].col, rgba, 4); }

void Renderer::upload_highlight(std::span<const std::uint8_t> w) { upload(hl_, w, 1); }

void Renderer::set_texture(const DrawTexture* t) {
  glDeleteTextures(GLsizei(tex_images_.size()), tex_images_.data());
  tex_images_.clear();
  tex_ranges_.clear();
  tex_bytes_ = 0;
  // The positions are read as 3 texels per slot: beyond the buffer
  // textures' limit the mesh is drawn untextured rather than collapsed.
  GLint max_texels = 0, max_side = 0;
  glGetIntegerv(GL_MAX_TEXTURE_BUFFER_SIZE, &max_texels);
  glGetIntegerv(GL_MAX_TEXTURE_SIZE, &max_side);
  if (t && !t->empty() && 3 * n_vertices_ > std::size_t(std::max(max_texels, 0))) {
    std::fprintf(stderr, "bmd-studio: the texture is not drawn: %zu vertices are beyond this GL's buffer textures\n",
                 n_vertices_);
    t = nullptr;
  }
  if (!t || t->empty()) {
    for (GLuint b : {tex_slot_vbo_, tex_uv_vbo_}) {
      glBindBuffer(GL_ARRAY_BUFFER, b);
      glBufferData(GL_ARRAY_BUFFER, 0, nullptr, GL_STATIC_DRAW);
    }
    return;
  }
  glBindBuffer(GL_ARRAY_BUFFER, tex_slot_vbo_);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(t->corner_slot.size() * sizeof(std::uint32_t)), t->corner_slot.data(),
               GL_STATIC_DRAW);
  glBindBuffer(GL_ARRAY_BUFFER, tex_uv_vbo_);
  glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(t->corner_uv.size() * sizeof(float)), t->corner_uv.data(), GL_STATIC_DRAW);
  tex_bytes_ = t->corner_slot.size() * sizeof(std::uint32_t) + t->corner_uv.size() * sizeof(float);
  for (const TextureImage& im : t->images) {
    GLuint id = 0;
    // Larger than this GL takes, or refused: the checker stands in (id 0).
    if (im.width > 0 && im.width <= max_side && im.height <= max_side) {
      for (int k = 0; k < 16 && glGetError() != GL_NO_ERROR; ++k) {
      }
      glGenTextures(1, &id);
      glBindTexture(GL_TEXTURE_2D, id);
      glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
      glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, im.width, im.height, 0, GL_RGBA, GL_UNSIGNED_BYTE, im.rgba.data());
      if (glGetError() != GL_NO_ERROR) {
        glDeleteTextures(1, &id);
        id = 0;
        std::fprintf(stderr, "bmd-studio: %s: texture image not uploaded\n", im.path.string().c_str());
        tex_images_.push_back(id);
        continue;
      }
      glGenerateMipmap(GL_TEXTURE_2D);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR_MIPMAP_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_REPEAT);
      glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_REPEAT);
      tex_bytes_ += im.rgba.size() * 4 / 3;  // with its mipmaps
    }
    tex_images_.push_back(id);
  }
  glBindTexture(GL_TEXTURE_2D, 0);
  tex_ranges_ = t->ranges;
}

// The textured variant of the mesh program is set up like the plain one
// (draw_view); this binds what it reads and draws each range with its image.
void Renderer::draw_textured(const ViewDraw& v) {
  const int pane = int(v.pane);
  const MeshGpu& geo = meshes_[shares_[pane] ? 1 - pane : pane];
  const std::pair<GLuint, GLenum> reads[4] = {
      {geo.pos, GL_R32F}, {geo.nrm, GL_R32I}, {meshes_[pane].col, GL_RGBA8}, {hl_, GL_R8}};
  const char* names[4] = {"u_positions", "u_normals", "u_colors", "u_highlights"};
  for (int i = 0; i < 4; ++i) {
    glActiveTexture(GLenum(GL_TEXTURE1 + i));
    glBindTexture(GL_TEXTURE_BUFFER, tex_buffers_[std::size_t(i)]);
    glTexBuffer(GL_TEXTURE_BUFFER, reads[i].second, reads[i].first);
    glUniform1i(loc(tex_prog_, names[i]), 1 + i);
  }
  glActiveTexture(GL_TEXTURE0);
  glUniform1i(loc(tex_prog_, "u_image"), 0);
  glBindVertexArray(tex_vao_);
  for (const DrawTexture::Range& r : tex_ranges_) {
    const bool image = r.image < tex_images_.size() && tex_images_[r.image] != 0;
    // A map that did not decode shows the checker too: the coordinates stay visible.
    glUniform1i(loc(tex_prog_, "u_texture_mode"), image ? 0 : r.image == SurfaceTexture::kNone ? 2 : 1);
    glBindTexture(GL_TEXTURE_2D, image ? tex_images_[r.image] : 0);
    glDrawArrays(GL_TRIANGLES, GLint(r.first), GLsizei(r.count));
  }
  glBindTexture(GL_TEXTURE_2D, 0);
}

void Renderer::clear(int w, int h) {
  glViewport(0, 0, w, h);
  glDisable(GL_SCISSOR_TEST);
  glDepthMask(GL_TRUE);
  glClearColor(0.085f, 0.09f, 0.10f, 0.f);
  glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT);
}

// Round point sprites on top of the mesh (always visible, even behind a
// fold), from `vao`'s positions: the marker program with the view's matrices.
void Renderer::begin_points(const ViewDraw& v, GLuint vao) {
  glDisable(GL_DEPTH_TEST);
  glEnable(GL_PROGRAM_POINT_SIZE);
  glUseProgram(marker_prog_);
  glUniformMatrix4fv(loc(marker_prog_, "u_view"), 1, GL_FALSE, glm::value_ptr(v.view));
  glUniformMatrix4fv(loc(marker_prog_, "u_proj"), 1, GL_FALSE, glm::value_ptr(v.proj));
  glBindVertexArray(vao);
}

void Renderer::draw_view(const ViewDraw& v, const DrawSettings& s, int target_h) {
  GLint vx = GLint(v.rect.x), vy = GLint(float(target_h) - v.rect.y - v.rect.h);
  GLsizei vw = GLsizei(v.rect.w), vh = GLsizei(v.rect.h);
  glViewport(vx, vy, vw, vh);
  // Scissor so each half of the split view clears only its own depth.
  glEnable(GL_SCISSOR_TEST);
  glScissor(vx, vy, vw, vh);
  glClear(GL_DEPTH_BUFFER_BIT);
  glDisable(GL_BLEND);
  if (!s.transparent) {
    glDisable(GL_DEPTH_TEST);
    glUseProgram(bg_prog_);
    glUniform3f(loc(bg_prog_, "u_top"), 0.30f, 0.31f, 0.34f);
    glUniform3f(loc(bg_prog_, "u_bottom"), 0.085f, 0.09f, 0.10f);
    glBindVertexArray(empty_vao_);
    glDrawArrays(GL_TRIANGLES, 0, 3);
  }
  if (!has_mesh()) {
    glDisable(GL_SCISSOR_TEST);
    return;
  }
  glEnable(GL_DEPTH_TEST);
  glDepthFunc(GL_LESS);
  glDisable(GL_CULL_FACE);  // open meshes show their inside
  glFrontFace(s.clockwise_front ? GL_CW : GL_CCW);  // what gl_FrontFacing calls front
  glDisable(GL_BLEND);

  // The geometry-shader variant only when the wireframe needs it: llvmpipe
  // pays noticeably for a GS stage. The texture is left out with the
  // wireframe and while the proxy stands in for a moving camera.
  const bool proxy = s.proxy && proxy_count_ > 0;
  const bool textured = v.textured && has_texture() && !s.wireframe && !proxy;
  const GLuint prog = textured ? tex_prog_ : s.wireframe ? wire_prog_ : mesh_prog_;
  glUseProgram(prog);
  glUniformMatrix4fv(loc(prog, "u_view"), 1, GL_FALSE, glm::value_ptr(v.view));
  glUniformMatrix4fv(loc(prog, "u_proj"), 1, GL_FALSE, glm::value_ptr(v.proj));
  glUniform2f(loc(prog, "u_viewport_size"), float(vw), float(vh));
  glUniform1i(loc(prog, "u_flat"), s.flat);
  glUniform1i(loc(prog, "u_use_vertex_color"), v.vertex_colors);
  glUniform1i(loc(prog, "u_wireframe"), s.wireframe);
  glUniform3f(loc(prog, "u_base_color"), 0.70f, 0.72f, 0.76f);
  glUniform3f(loc(prog, "u_highlight_color"), 1.0f, 0.62f, 0.10f);
  glUniform3f(loc(prog, "u_back_color"), 0.42f, 0.62f, 0.30f);  // olive: apart from the grey and the red/blue overlay
  glUniform1f(loc(prog, "u_wire_width"), 0.6f * s.pixel_scale);
  if (textured) {
    draw_textured(v);
  } else {
    glBindVertexArray(meshes_[int(v.pane)].vao);
    // The element buffer is part of the VAO's state: choose it per draw.
    glBindBuffer(GL_ELEMENT_ARRAY_BUFFER, proxy ? proxy_ebo_ : ebo_);
    glDrawElements(GL_TRIANGLES, proxy ? proxy_count_ : index_count_, GL_UNSIGNED_INT, nullptr);
  }

  if (!v.marks.empty()) {
    // Crossing faces: a dot of fixed size in pixels with the marker's dark
    // rim, on top, so one crossing shows at any zoom (its faces' colour is a
    // pixel or two from afar, and often inside a fold).
    glBindBuffer(GL_ARRAY_BUFFER, marks_vbo_);
    glBufferData(GL_ARRAY_BUFFER, GLsizeiptr(v.marks.size() * sizeof(float)), v.marks.data(), GL_STREAM_DRAW);
    begin_points(v, marks_vao_);
    glUniform1f(loc(marker_prog_, "u_point_size"), 8.f * s.pixel_scale);
    glUniform3f(loc(marker_prog_, "u_color"), v.mark_rgb[0], v.mark_rgb[1], v.mark_rgb[2]);
    glDrawArrays(GL_POINTS, 0, GLsizei(v.marks.size() / 3));
    glEnable(GL_DEPTH_TEST);
  }

  if (s.marker) {
    float pts[6] = {s.marker->x, s.marker->y, s.marker->z, 0, 0, 0};
    int n = 1;
    if (s.marker_end) {
      pts[3] = s.marker_end->x;
      pts[4] = s.marker_end->y;
      pts[5] = s.marker_end->z;
      n = 2;
    }
    glBindBuffer(GL_ARRAY_BUFFER, marker_vbo_);
    glBufferSubData(GL_ARRAY_BUFFER, 0, sizeof pts, pts);
    begin_points(v, marker_vao_);
    glUniform1f(loc(marker_prog_, "u_point_size"), 11.f * s.pixel_scale);
    glUniform3f(loc(marker_prog_, "u_color"), 1.0f, 0.85f, 0.2f);
    glDrawArrays(GL_POINTS, 0, 1);
    if (n == 2) {
      glUniform1f(loc(marker_prog_, "u_point_size"), 8.f * s.pixel_scale);
      glUniform3f(loc(marker_prog_, "u_color"), 0.3f, 0.9f, 1.0f);
      glDrawArrays(GL_POINTS, 1, 1);
    }
  }
  glBindVertexArray(0);
  glDisable(GL_SCISSOR_TEST);
  glDisable(GL_DEPTH_TEST);
  glFrontFace(GL_CCW);  // GL's default again for whoever draws next
}

void Renderer::release_offscreen() {
  if (ms_fbo_) glDeleteFramebuffers(1, &ms_fbo_);
  if (resolve_fbo_) glDeleteFramebuffers(1, &resolve_fbo_);
  if (ms_color_) glDeleteRenderbuffers(1, &ms_color_);
  if (ms_depth_) glDeleteRenderbuffers(1, &ms_depth_);
  if (resolve_color_) glDeleteRenderbuffers(1, &resolve_color_);
  ms_fbo_ = resolve_fbo_ = ms_color_ = ms_depth_ = resolve_color_ = 0;
  off_w_ = off_h_ = 0;
}

bool Renderer::begin_offscreen(int w, int h, std::string& error) {
  GLint max_size = 0;
  glGetIntegerv(GL_MAX_RENDERBUFFER_SIZE, &max_size);
  if (w <= 0 || h <= 0 || w > max_size || h > max_size) {
    error = "screenshot size " + std::to_string(w) + "x" + std::to_string(h) + " not supported (max " +
            std::to_string(max_size) + ")";
    return false;
  }
  if (w != off_w_ || h != off_h_) {
    release_offscreen();
    GLint max_samples = 0;
    glGetIntegerv(GL_MAX_SAMPLES, &max_samples);
    GLsizei samples = std::min<GLint>(4, max_samples);
    glGenFramebuffers(1, &ms_fbo_);
    glGenRenderbuffers(1, &ms_color_);
    glGenRenderbuffers(1, &ms_depth_);
    glBindRenderbuffer(GL_RENDERBUFFER, ms_color_);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_RGBA8, w, h);
    glBindRenderbuffer(GL_RENDERBUFFER, ms_depth_);
    glRenderbufferStorageMultisample(GL_RENDERBUFFER, samples, GL_DEPTH_COMPONENT24, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, ms_color_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_ATTACHMENT, GL_RENDERBUFFER, ms_depth_);
    bool ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    glGenFramebuffers(1, &resolve_fbo_);
    glGenRenderbuffers(1, &resolve_color_);
    glBindRenderbuffer(GL_RENDERBUFFER, resolve_color_);
    glRenderbufferStorage(GL_RENDERBUFFER, GL_RGBA8, w, h);
    glBindFramebuffer(GL_FRAMEBUFFER, resolve_fbo_);
    glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_RENDERBUFFER, resolve_color_);
    ok = ok && glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
    if (!ok) {
      release_offscreen();
      glBindFramebuffer(GL_FRAMEBUFFER, 0);
      error = "could not create a " + std::to_string(w) + "x" + std::to_string(h) + " framebuffer";
      return false;
    }
    off_w_ = w;
    off_h_ = h;
  }
  glBindFramebuffer(GL_FRAMEBUFFER, ms_fbo_);
  return true;
}

void Renderer::end_offscreen(std::vector<std::uint8_t>& rgba) {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, ms_fbo_);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, resolve_fbo_);
  glBlitFramebuffer(0, 0, off_w_, off_h_, 0, 0, off_w_, off_h_, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_READ_FRAMEBUFFER, resolve_fbo_);
  rgba.resize(std::size_t(off_w_) * off_h_ * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadPixels(0, 0, off_w_, off_h_, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  // GL rows run bottom-up; images top-down.
  std::vector<std::uint8_t> row(std::size_t(off_w_) * 4);
  for (int y = 0; y < off_h_ / 2; ++y) {
    auto* a = rgba.data() + std::size_t(y) * row.size();
    auto* b = rgba.data() + std::size_t(off_h_ - 1 - y) * row.size();
    std::memcpy(row.data(), a, row.size());
    std::memcpy(a, b, row.size());
    std::memcpy(b, row.data(), row.size());
  }
}

void Renderer::release_scene_cache() {
  if (cache_.fbo) glDeleteFramebuffers(1, &cache_.fbo);
  if (cache_.color) glDeleteTextures(1, &cache_.color);
  if (cache_.depth) glDeleteRenderbuffers(1, &cache_.depth);
  cache_ = SceneCache{};
}

bool Renderer::prepare_scene_cache(int w, int h) {
  SceneCache& c = cache_;
  if (c.w == w && c.h == h && (c.fbo || c.failed)) return c.fbo != 0;
  release_scene_cache();
  glGenFramebuffers(1, &c.fbo);
  glGenTextures(1, &c.color);
  glBindTexture(GL_TEXTURE_2D, c.color);
  glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, w, h, 0, GL_RGBA, GL_UNSIGNED_BYTE, nullptr);
  glGenRenderbuffers(1, &c.depth);
  glBindRenderbuffer(GL_RENDERBUFFER, c.depth);
  glRenderbufferStorage(GL_RENDERBUFFER, GL_DEPTH24_STENCIL8, w, h);
  glBindFramebuffer(GL_FRAMEBUFFER, c.fbo);
  glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, c.color, 0);
  glFramebufferRenderbuffer(GL_FRAMEBUFFER, GL_DEPTH_STENCIL_ATTACHMENT, GL_RENDERBUFFER, c.depth);
  const bool ok = glCheckFramebufferStatus(GL_FRAMEBUFFER) == GL_FRAMEBUFFER_COMPLETE;
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  if (!ok) release_scene_cache();
  c.w = w;
  c.h = h;
  c.failed = !ok;
  return ok;
}

void Renderer::begin_scene_cache() { glBindFramebuffer(GL_FRAMEBUFFER, cache_.fbo); }

void Renderer::blit_scene_cache() {
  glBindFramebuffer(GL_READ_FRAMEBUFFER, cache_.fbo);
  glBindFramebuffer(GL_DRAW_FRAMEBUFFER, 0);
  glBlitFramebuffer(0, 0, cache_.w, cache_.h, 0, 0, cache_.w, cache_.h, GL_COLOR_BUFFER_BIT, GL_NEAREST);
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
}

void Renderer::read_default_framebuffer(int w, int h, std::vector<std::uint8_t>& rgba) {
  glBindFramebuffer(GL_FRAMEBUFFER, 0);
  rgba.resize(std::size_t(w) * h * 4);
  glPixelStorei(GL_PACK_ALIGNMENT, 1);
  glReadBuffer(GL_BACK);
  glReadPixels(0, 0, w, h, GL_RGBA, GL_UNSIGNED_BYTE, rgba.data());
  std::vector<std::uint8_t> row(std::size_t(w) * 4);
  for (int y = 0; y < h / 2; ++y) {
    auto* a = rgba.data() + std::size_t(y) * row.size();
    auto* b = rgba.data() + std::size_t(h - 1 - y) * row.size();
    std::memcpy(row.data(), a, row.size());
    std::memcpy(a, b, row.size());
    std::memcpy(b, row.data(), row.size());
  }
}

}  // namespace bmd::viewer
