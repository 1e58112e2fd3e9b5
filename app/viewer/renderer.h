// All OpenGL of the 3D view: shaders, per-mesh buffers, the background, an
// offscreen multisampled framebuffer for screenshots of any size and the
// window's scene cache. The renderer creates and deletes every GL object it uses.
#pragma once

#include "camera.h"
#include "memory_use.h"
#include "pane_id.h"
#include "texture.h"
#include "core/topology.h"

#include <epoxy/gl.h>
#include <glm/glm.hpp>

#include <array>
#include <cstdint>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <vector>

namespace bmd::viewer {

struct ViewDraw {
  Rect rect;  // in pixels of the render target, origin top-left
  glm::mat4 view{1}, proj{1};
  PaneId pane = PaneId::B;
  bool vertex_colors = false;  // curvature overlay
  bool textured = false;       // the file's texture (set_texture) in place of the colours
  // Points drawn on top at a fixed size in pixels (x, y, z each): the
  // self-intersection overlay's crossing faces. Empty: none.
  std::span<const float> marks;
  float mark_rgb[3] = {1, 1, 0};
};

struct DrawSettings {
  bool flat = false;
  bool wireframe = false;
  bool transparent = false;              // no gradient behind the mesh
  bool clockwise_front = false;          // faces wound clockwise are the front ones (View > Flip orientation)
  float pixel_scale = 1;                 // wire width and marker size scale with the target
  bool proxy = false;                    // draw the simplified proxy, if there is one (the camera moves)
  std::optional<glm::vec3> marker;       // pick centre
  std::optional<glm::vec3> marker_end;   // point under the cursor while dragging
};

class Renderer {
 public:
  Renderer() = default;
  Renderer(const Renderer&) = delete;
  Renderer& operator=(const Renderer&) = delete;
  ~Renderer();

  // Compiles the embedded shaders; false with a message on failure.
  bool init(std::string& error);

  // Connectivity shared by both slots (same mesh, different positions).
  // Buffers hold the vertices in the topology's slot order (a Morton curve);
  // uploads take arrays already in that order (render_arrays.h builds them
  // so) and copy them as they are. The triangles start in the topology's
  // order, without a proxy; set_draw_indices then gives meshoptimizer's
  // vertex-cache order and the proxy (render_arrays.h says why).
  void set_topology(const MeshTopology& topology);
  void set_draw_indices(std::span<const std::uint32_t> full, std::span<const std::uint32_t> proxy);
  bool has_proxy() const { return proxy_count_ > 0; }
  void upload_geometry(PaneId s, std::span<const float> positions, std::span<const std::uint32_t> normals);
  // PaneId s draws `with`'s positions and normals (the panes show the same
  // arrays) and frees its own, until its next upload_geometry. Uploading
  // `with` while s shares it changes what s shows too: the caller uploads s.
  void share_geometry(PaneId s, PaneId with);
  bool shares_geometry(PaneId s) const { return shares_[int(s)]; }
  bool upload_colors(PaneId s, std::span<const std::uint8_t> rgba);  // RGBA8 per vertex; false: refused (size)
  void upload_highlight(std::span<const std::uint8_t> weights);    // both slots; 255 = highlighted
  // The file's texture (texture.h) for views drawn `textured`: its corners
  // read the panes' own buffers, so steps need no upload here. Null: none.
  // Drawn untextured with the wireframe and while the proxy stands in.
  void set_texture(const DrawTexture* texture);
  bool has_texture() const { return !tex_ranges_.empty(); }
  bool has_mesh() const { return index_count_ > 0; }
  // The stores of the mesh buffers as given to GL, by what they hold. On
  // llvmpipe they are process memory (a malloc'd copy of each upload).
  std::vector<BufferBytes> buffers() const;

  // Clears the whole target; each view then draws its own gradient, so the
  // two halves of a split view are pixel-identical for identical meshes.
  void clear(int target_w, int target_h);
  void draw_view(const ViewDraw& v, const DrawSettings& s, int target_h);

  // Screenshots: render into a w x h multisampled FBO, then read it back as
  // top-down RGBA rows.
  bool begin_offscreen(int w, int h, std::string& error);
  void end_offscreen(std::vector<std::uint8_t>& rgba);

  // The scene cache: the last rendered 3D views of the window (colour + depth),
  // reused while nothing they show changes, so that progress redraws during a
  // step on a software rasteriser cost a blit instead of a scene.
  // prepare_scene_cache makes it w x h (invalid after a resize); false when
  // it cannot be made, and the caller draws straight to the window instead.
  bool prepare_scene_cache(int w, int h);
  bool scene_cache_valid() const { return cache_.valid; }
  void invalidate_scene_cache() { cache_.valid = false; }
  // Draw into the cache between these two; then blit it to the window.
  void begin_scene_cache();
  void end_scene_cache() { cache_.valid = true; }
  void blit_scene_cache();

  // Reads the default framebuffer (after drawing a frame) as top-down RGBA.
  static void read_default_framebuffer(int w, int h, std::vector<std::uint8_t>& rgba);

 private:
  void begin_points(const ViewDraw& v, GLuint vao);
  struct MeshGpu {
    GLuint vao = 0, pos = 0, nrm = 0, col = 0;
  };
  // Points slot s's position and normal attributes at `from`'s buffers.
  void bind_geometry(PaneId s, PaneId from);
  void release_offscreen();
  void release_scene_cache();
  template <class T>
  bool upload(GLuint buffer, std::span<const T> data, int components);  // false: refused (size)

  void draw_textured(const ViewDraw& v);

  GLuint mesh_prog_ = 0, wire_prog_ = 0, bg_prog_ = 0, marker_prog_ = 0, tex_prog_ = 0;
  // The texture: corner slots and coordinates, one buffer texture per
  // per-slot buffer it reads (positions, normals, colours, highlight), the
  // decoded images (0 where one did not decode) and the draw ranges.
  GLuint tex_vao_ = 0, tex_slot_vbo_ = 0, tex_uv_vbo_ = 0;
  std::array<GLuint, 4> tex_buffers_{};
  std::vector<GLuint> tex_images_;
  std::vector<DrawTexture::Range> tex_ranges_;
  std::size_t tex_bytes_ = 0;
  GLuint empty_vao_ = 0, marker_vao_ = 0, marker_vbo_ = 0, marks_vao_ = 0, marks_vbo_ = 0;
  GLuint ebo_ = 0, proxy_ebo_ = 0;
  GLsizei proxy_count_ = 0;
  std::array<MeshGpu, 2> meshes_{};
  GLuint hl_ = 0;  // the highlight, one buffer for both slots
  std::array<bool, 2> shares_{};  // slot draws the other's geometry (share_geometry)
  GLsizei index_count_ = 0;
  std::size_t n_vertices_ = 0;
  std::map<GLuint, std::size_t> store_bytes_;  // each buffer's store as last given to GL

  GLuint ms_fbo_ = 0, ms_color_ = 0, ms_depth_ = 0, resolve_fbo_ = 0, resolve_color_ = 0;
  int off_w_ = 0, off_h_ = 0;

  struct SceneCache {
    GLuint fbo = 0, color = 0, depth = 0;
    int w = 0, h = 0;
    bool valid = false;
    bool failed = false;  // this size could not be made: not retried every frame
  };
  SceneCache cache_;
};

}  // namespace bmd::viewer
