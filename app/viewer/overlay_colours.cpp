// The overlays' colours: the curvature range and the per-vertex colours of
// each pane's overlay, redone when the document or the overlay changes.
#include "viewer.h"

#include "colormap.h"

#include <algorithm>

namespace bmd::viewer {

void Viewer::refit_curvature_range() {
  // Fitted to the mesh as loaded, then held fixed so colours compare across steps.
  float r = abs_percentile(s_.doc.before().curvature, s_.view.curvature_percentile);
  s_.view.curvature_range = r > 0 ? r : 1.f;
  recolor();
}

void Viewer::recolor() {
  recolor_slot(Slot::Before);
  recolor_slot(Slot::After);
}

// After a step only its pane changed: its colours alone are redone and uploaded.
void Viewer::recolor_slot(Slot s) {
  std::vector<std::uint8_t>& rgb = s == Slot::Before ? s_.scene.before_rgb : s_.scene.after_rgb;
  const Pane& p = s_.doc.pane(s);
  // A step is writing the pane's positions: its colours follow its geometry.
  if (s_.doc.stepping(s)) return;
  const Mesh& mesh = *p.current;
  // Per-vertex values in slot order, for the overlays that are not the curvature.
  auto to_slots = [&](const std::vector<float>& per_vertex) {
    std::vector<float> slots(per_vertex.size());
    for (std::size_t v = 0; v < per_vertex.size(); ++v) slots[std::size_t(s_.doc.slot_of(int(v)))] = per_vertex[v];
    return slots;
  };
  switch (s_.view.overlay) {
    case OverlayKind::Curvature: colorize_symmetric(p.arrays->curvature, s_.view.curvature_range, rgb); break;
    case OverlayKind::NormalError: {
      // Judged per face; shown per vertex as the mean over its faces (the
      // renderer's colours are per vertex). Grey until judged.
      const bool have = p.judged_overlays && p.judged_hash == p.positions_hash &&
                        p.face_error_deg.size() == mesh.n_faces();
      std::vector<float> v = have ? face_values_to_vertices(mesh, p.face_error_deg)
                                  : std::vector<float>(mesh.n_vertices(), NAN);
      colorize_sequential(to_slots(v), s_.view.error_range_deg, rgb);
      break;
    }
    case OverlayKind::Displacement: {
      const Mesh& o = s_.doc.original();
      const double e = s_.doc.mean_edge() > 0 ? s_.doc.mean_edge() : 1.0;
      std::vector<float> v(mesh.n_vertices());
      for (auto vh : mesh.vertices())
        v[std::size_t(vh.idx())] = float((mesh.point(vh) - o.point(vh)).norm() / e);
      colorize_sequential(to_slots(v), s_.view.displacement_range_edges, rgb);
      break;
    }
    case OverlayKind::SelfIntersections: {
      const bool have = p.judged_overlays && p.judged_hash == p.positions_hash &&
                        p.intersecting_faces.size() == mesh.n_faces();
      std::vector<float> v(mesh.n_vertices(), have ? 0.f : NAN);
      if (have)
        for (auto f : mesh.faces())
          if (p.intersecting_faces[std::size_t(f.idx())])
            for (auto vh : mesh.fv_range(f)) v[std::size_t(vh.idx())] = 1.f;
      colorize_sequential(to_slots(v), 1.f, rgb);  // crossing faces yellow, the rest dark
      break;
    }
    case OverlayKind::FileColours: {
      // Per file vertex; a copy made for the filter shows its original's.
      const FileAttributes& a = s_.doc.attributes();
      const std::size_t n = mesh.n_vertices();
      rgb.assign(4 * n, 128);
      for (std::size_t v = 0; v < n; ++v) {
        std::size_t f = v < a.file_vertices ? v : std::size_t(a.copy_of[v - a.file_vertices]);
        if (3 * f + 2 >= a.colors.size()) continue;  // no colours: grey
        std::uint8_t* c = &rgb[4 * std::size_t(s_.doc.slot_of(int(v)))];
        for (int k = 0; k < 3; ++k) c[k] = std::uint8_t(std::clamp(a.colors[3 * f + k], 0.f, 1.f) * 255.f + 0.5f);
        c[3] = 255;
      }
      break;
    }
  }
  if (s == Slot::Before) s_.scene.dirty_colors_before = true;
  else s_.scene.dirty_colors_after = true;
}

}  // namespace bmd::viewer
