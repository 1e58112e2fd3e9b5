// The overlays' colours: the curvature range and the per-vertex colours of
// each pane's overlay (overlay.h), redone when the document or the overlay
// changes.
#include "viewer.h"

#include "colormap.h"


namespace bmd::viewer {

void Viewer::refit_curvature_range() {
  // Fitted to the mesh as loaded, then held fixed so colours compare across steps.
  float r = abs_percentile(s_.doc.before().curvature, s_.view.curvature_percentile);
  s_.view.curvature_range = r > 0 ? r : 1.f;
  recolor();
}

void Viewer::recolor() {
  recolor_pane(PaneId::A);
  recolor_pane(PaneId::B);
}

// After a step only its pane changed: its colours alone are redone and uploaded.
void Viewer::recolor_pane(PaneId s) {
  // A step is writing the pane's positions: its colours follow its geometry.
  if (s_.doc.stepping(s)) return;
  overlay_rgba(make_overlay(s_.view.overlay, s_.doc, s, s_.view.ranges()),
               s == PaneId::A ? s_.scene.before_rgb : s_.scene.after_rgb);
  // The crossing faces' marks go with the self-intersection colours.
  s_.scene.marks[int(s)] =
      s_.view.overlay == OverlayKind::SelfIntersections ? crossing_marks(s_.doc, s) : std::vector<float>{};
  if (s == PaneId::A) s_.scene.dirty_colors_before = true;
  else s_.scene.dirty_colors_after = true;
}

}  // namespace bmd::viewer
