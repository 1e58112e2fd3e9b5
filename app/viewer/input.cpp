// Input: the queued GLFW events become camera moves, picks and key commands.
// The camera and picking only get the mouse when ImGui does not want it.
#include "viewer.h"

#include "core/errors.h"

#include <GLFW/glfw3.h>
#include <imgui.h>

#include <algorithm>
#include <cmath>

namespace bmd::viewer {

namespace {
// The drag's scale when zoomed out (update_pick): pixels per mean edge.
constexpr double kPickPixelsPerEdge = 12;
}  // namespace

void Viewer::process_input() {
  ImGuiIO& io = ImGui::GetIO();
  std::vector<InputEvent> events;
  events.swap(s_.input.events);
  for (const auto& e : events) handle_event(e);
  update_drag();

  // The wheel while picking: the radius in 5 % steps, finer than a drag at
  // any zoom (the drag's end no longer sets it until the release).
  if (s_.input.drag == DragMode::Pick && io.MouseWheel != 0 && s_.pick.centre && !s_.doc.stepping(s_.pick.pane)) {
    const double e = s_.doc.edge_unit();
    const double from = s_.pick.radius > 0 ? s_.pick.radius : e;
    s_.pick.wheel_radius = true;
    set_pick_radius(from * std::pow(1.05, double(io.MouseWheel)));
    char buf[96];
    std::snprintf(buf, sizeof buf, "Picking: r = %.4g (%.2f e) by the wheel; release to commit", s_.pick.radius,
                  s_.pick.radius / e);
    set_status(buf);
  }
  if (s_.doc.has_mesh() && !io.WantCaptureMouse && io.MouseWheel != 0 && s_.input.drag == DragMode::None) {
    glm::vec2 c = cursor_fb();
    auto rects = view_rects(view_area_fb());
    for (std::size_t i = 0; i < rects.size(); ++i) {
      const Rect& r = rects[i];
      if (!r.contains(c)) continue;
      Camera& cam = view_camera(i);
      auto hit = pick_ray(view_pane(i), cam.ray(c, r));
      glm::dvec3 anchor = hit ? hit->point : cam.on_view_plane(c, r, cam.target);
      cam.zoom_toward(anchor, std::pow(0.87, double(io.MouseWheel)));
      s_.view.camera_moved_at = glfwGetTime();
    }
  }
  if (!s_.input.dropped.empty()) {
    std::string p = s_.input.dropped.back();
    s_.input.dropped.clear();
    request_open(p);
  }
}

std::optional<Hit> Viewer::pick_at(glm::vec2 c, PaneId* pane_out, Rect* rect_out) {
  auto rects = view_rects(view_area_fb());
  for (std::size_t i = 0; i < rects.size(); ++i) {
    if (!rects[i].contains(c)) continue;
    PaneId pane = view_pane(i);
    if (pane_out) *pane_out = pane;
    if (rect_out) *rect_out = rects[i];
    return pick_ray(pane, view_camera(i).ray(c, rects[i]));
  }
  return std::nullopt;
}

PickKey Viewer::pick_key(PaneId pane) const {
  return {s_.doc.topology().id, s_.doc.pane(pane).positions_hash};
}

std::optional<Hit> Viewer::pick_ray(PaneId pane, const Ray& ray) {
  const Mesh* mesh = s_.doc.mesh(pane);
  if (!mesh) return std::nullopt;  // a step job holds it: its positions are being written
  return picker(pane).pick(*mesh, s_.doc.shared_topology(), pick_key(pane), ray, pick_positions(pane));
}

// The pane's render positions (floats by slot), which the BVH shares.
std::shared_ptr<const std::vector<float>> Viewer::pick_positions(PaneId pane) const {
  std::shared_ptr<const VertexArrays> a = s_.doc.shared_arrays(pane);
  const std::vector<float>* p = &a->positions;
  return {std::move(a), p};
}

bool Viewer::pick_key_on_screen(const PickScene& scene) const {
  const std::size_t views = view_rects(view_area_fb()).size();
  for (std::size_t i = 0; i < views; ++i)
    if (scene.holds(pick_key(view_pane(i)))) return true;
  return false;
}

// Panes that show the same positions (both as loaded, after a load or a
// Reset) share one BVH: a BVH is about 110 bytes per vertex. Otherwise a
// scene that no view on screen needs is rebuilt for the pane.
PickScene& Viewer::picker(PaneId pane) {
  const PickKey key = pick_key(pane);
  for (PickScene& p : pickers_)
    if (p.holds(key)) return p;
  for (PickScene& p : pickers_)
    if (!pick_key_on_screen(p)) return p;
  return pickers_[int(pane)];
}

// Idle: bring the BVHs of the panes on screen up to date on their own thread
// (after a load or a step), so the next pick does not wait, and free a BVH
// no view on screen shows (the split view turned off; a pane that stepped
// away from the positions the other still shows keeps its own). Not while
// a job runs: it has the CPU.
void Viewer::prewarm_picking() {
  // Not before a new mesh's first frame, which has the cores to itself.
  if (!s_.doc.has_mesh() || s_.work.job || s_.frame <= s_.load_frame) return;
  auto rects = view_rects(view_area_fb());
  for (std::size_t i = 0; i < rects.size(); ++i) {
    const PaneId pane = view_pane(i);
    if (const Mesh* mesh = s_.doc.mesh(pane)) picker(pane).update(*mesh, s_.doc.shared_topology(), pick_key(pane), pick_positions(pane));
  }
  for (PickScene& p : pickers_)
    if (!pick_key_on_screen(p)) p.release_if_idle();
}

bool Viewer::camera_moving() const {
  const bool dragging = s_.input.drag == DragMode::Rotate || s_.input.drag == DragMode::Pan;
  return dragging || glfwGetTime() - s_.view.camera_moved_at < 0.15;
}

void Viewer::handle_event(const InputEvent& e) {
  ImGuiIO& io = ImGui::GetIO();
  if (e.type == InputEvent::Type::Key) {
    handle_key(e.code, e.mods);
    return;
  }
  glm::vec2 c = e.pos * (float(fb_w_) / float(win_w_));
  if (e.type == InputEvent::Type::Move) {
    drag_to(c);
    return;
  }
  if (e.type == InputEvent::Type::Release) {
    if (s_.input.drag != DragMode::None && e.code == s_.input.drag_button) {
      if (s_.input.drag == DragMode::Pick) {
        update_pick(c);
        commit_pick();
      }
      if (s_.input.drag == DragMode::Paint)
        set_status(std::to_string(s_.doc.selected_count()) + " vertices selected");
      if (s_.input.drag == DragMode::Lasso) {
        s_.brush.lasso_points.push_back(c);
        commit_lasso();
      }
      s_.input.drag = DragMode::None;
      s_.input.drag_button = -1;
    }
    return;
  }
  // Press: the camera and picking only get what ImGui does not want.
  if (io.WantCaptureMouse || s_.input.drag != DragMode::None || !s_.doc.has_mesh()) return;
  Rect rect;
  bool inside = false;
  std::size_t view = 0;
  auto rects = view_rects(view_area_fb());
  for (std::size_t i = 0; i < rects.size(); ++i)
    if (rects[i].contains(c)) rect = rects[i], view = i, inside = true;
  if (!inside) return;
  s_.input.drag_rect = rect;
  s_.input.drag_view = view;
  s_.input.drag_last = c;
  s_.input.drag_button = e.code;
  if (e.code == GLFW_MOUSE_BUTTON_LEFT) {
    bool ctrl = (e.mods & GLFW_MOD_CONTROL) != 0;
    if (s_.brush.lasso) {
      // As the brush: Shift adds (as does a plain drag), Ctrl removes.
      s_.brush.subtract = ctrl;
      s_.brush.lasso_points.assign(1, c);
      s_.input.drag = DragMode::Lasso;
      return;
    }
    if (s_.brush.on) {
      // Shift adds (as does a plain drag), Ctrl removes: MeshLab's and Blender's habit.
      s_.brush.subtract = ctrl;
      s_.input.drag = DragMode::Paint;
      paint_at(c);
      return;
    }
    if (s_.pick.mode || ctrl) {
      // Judging only reads the meshes, as the pick does; every other job may
      // be replacing or writing them.
      if (s_.work.job && s_.work.job->kind() != Job::Kind::Evaluate) {
        set_status("Busy: wait for the current job (" + s_.work.job->label() + ") before picking", true);
        s_.input.drag_button = -1;
        return;
      }
      PaneId pane = PaneId::B;
      auto hit = pick_at(c, &pane, nullptr);
      if (!hit) {
        set_status("Pick: press on the surface, on a region that should be smooth", true);
        s_.input.drag_button = -1;
        return;
      }
      s_.pick.centre = hit;
      s_.pick.nearest_corner = -1;
      double best = 1e300;
      const Mesh& m = *s_.doc.mesh(pane);  // there: the pick found it on this pane's mesh
      for (int k = 0; k < 3; ++k) {
        const int vi = hit->corners[std::size_t(k)];
        double d = glm::length(to_glm(m.point(Mesh::VertexHandle(vi))) - hit->point);
        if (d < best) best = d, s_.pick.nearest_corner = vi;
      }
      s_.pick.pane = pane;
      // A pane that runs a method takes the pick's parameters (and becomes
      // active); a press on A as loaded measures the noise there for the
      // active pane, as the paper's before/after picking does.
      if (!s_.doc.pane(pane).method.as_loaded()) s_.doc.set_active(pane);
      s_.pick.end = hit->point;
      s_.pick.end_on_surface = true;
      s_.pick.radius = 0;
      s_.pick.wheel_radius = false;
      s_.pick.estimate.reset();
      s_.pick.error.clear();
      s_.pick.dragging = true;
      s_.pick.show_marker = true;
      set_highlight({});
      s_.input.drag = DragMode::Pick;
      set_status("Picking: drag outward to set the radius, release to commit");
      return;
    }
    bool dbl = e.time - s_.input.last_left_press < 0.35 && glm::length(e.pos - s_.input.last_left_pos) < 6;
    s_.input.last_left_press = e.time;
    s_.input.last_left_pos = e.pos;
    if (dbl) {
      if (auto hit = pick_at(c)) {
        view_camera(s_.input.drag_view).set_center(hit->point);
        set_status("Rotation centre set");
      }
      s_.input.last_left_press = -1;
      s_.input.drag_button = -1;
      return;
    }
    s_.input.drag = DragMode::Rotate;
  } else if (e.code == GLFW_MOUSE_BUTTON_RIGHT || e.code == GLFW_MOUSE_BUTTON_MIDDLE) {
    s_.input.drag = DragMode::Pan;
  } else {
    s_.input.drag_button = -1;
  }
}

void Viewer::update_drag() { drag_to(cursor_fb()); }

void Viewer::drag_to(glm::vec2 c) {
  if (s_.input.drag == DragMode::None || c == s_.input.drag_last) return;
  switch (s_.input.drag) {
    case DragMode::Rotate:
      view_camera(s_.input.drag_view).rotate(s_.input.drag_last, c, s_.input.drag_rect);
      s_.view.camera_moved_at = glfwGetTime();
      break;
    case DragMode::Pan:
      view_camera(s_.input.drag_view).pan(c - s_.input.drag_last, s_.input.drag_rect);
      s_.view.camera_moved_at = glfwGetTime();
      break;
    case DragMode::Pick: update_pick(c); break;
    case DragMode::Paint: paint_at(c); break;
    case DragMode::Lasso:
      if (glm::length(c - s_.brush.lasso_points.back()) >= 2.f) s_.brush.lasso_points.push_back(c);
      break;
    case DragMode::None: break;
  }
  s_.input.drag_last = c;
}

void Viewer::paint_at(glm::vec2 c) {
  PaneId pane = PaneId::B;
  auto hit = pick_at(c, &pane, nullptr);
  if (!hit) return;
  const double r = double(s_.brush.radius_edges) * s_.doc.edge_unit();
  s_.doc.paint_selection(pane, Vec3(hit->point.x, hit->point.y, hit->point.z), r, !s_.brush.subtract);
  refresh_highlight();
}

// The vertices whose screen position falls inside the lasso (even-odd rule),
// on the pane of the view it was drawn in: front-facing and unoccluded ones
// only, unless "through" is ticked (then every vertex inside, back or front).
void Viewer::commit_lasso() {
  std::vector<glm::vec2> poly = std::move(s_.brush.lasso_points);
  s_.brush.lasso_points.clear();
  if (poly.size() < 3) {
    set_status("Lasso: drag around the part to select", true);
    return;
  }
  const PaneId pane = view_pane(s_.input.drag_view);
  const Mesh* mesh = s_.doc.mesh(pane);
  if (!mesh) {
    set_status("Lasso: a step is moving this pane's vertices; try again once it is done", true);
    return;
  }
  const Camera& cam = view_camera(s_.input.drag_view);
  const Rect& rect = s_.input.drag_rect;
  const Mesh& m = *mesh;
  glm::vec2 lo = poly[0], hi = poly[0];
  for (const glm::vec2& q : poly) lo = glm::min(lo, q), hi = glm::max(hi, q);
  auto inside = [&](glm::vec2 p) {
    if (p.x < lo.x || p.y < lo.y || p.x > hi.x || p.y > hi.y) return false;
    bool in = false;
    for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++)
      if ((poly[i].y > p.y) != (poly[j].y > p.y) &&
          p.x < (poly[j].x - poly[i].x) * (p.y - poly[i].y) / (poly[j].y - poly[i].y) + poly[i].x)
        in = !in;
    return in;
  };
  const double tol = 0.25 * s_.doc.edge_unit();
  const glm::dvec3 eye = cam.eye();
  std::vector<int> chosen;
  for (auto v : m.vertices()) {
    if (m.is_isolated(v)) continue;
    const glm::dvec3 p = to_glm(m.point(v));
    if (glm::dot(p - eye, cam.forward()) <= 0) continue;  // behind the camera
    const glm::vec2 sp = cam.project(p, rect);
    if (!inside(sp)) continue;
    if (!s_.brush.through) {
      // Seen: the first surface along the ray from the eye is at the vertex.
      Ray ray;
      ray.origin = eye;
      ray.dir = glm::normalize(p - eye);
      const auto hit = pick_ray(pane, ray);
      if (!hit) continue;
      const bool own = std::find(hit->corners.begin(), hit->corners.end(), v.idx()) != hit->corners.end();
      if (!own && glm::length(hit->point - p) > tol) continue;
    }
    chosen.push_back(v.idx());
  }
  const std::size_t changed = s_.doc.select_vertices(chosen, !s_.brush.subtract);
  refresh_highlight();
  set_status("Lasso: " + std::to_string(changed) + " vertices " + (s_.brush.subtract ? "deselected" : "selected") +
             (s_.brush.through ? " (through)" : "") + "; " + std::to_string(s_.doc.selected_count()) + " in all");
}

void Viewer::update_pick(glm::vec2 c) {
  PickState& p = s_.pick;
  // No pick (and no estimate) on a pane whose positions a step is writing:
  // the drag resumes once the step's shape is in.
  if (!p.centre || s_.doc.stepping(p.pane)) return;
  const Camera& cam = view_camera(s_.input.drag_view);
  auto hit = pick_ray(p.pane, cam.ray(c, s_.input.drag_rect));
  // On the surface where there is one; where the cursor leaves the mesh, on
  // the view-aligned plane through the centre.
  glm::dvec3 end = hit ? hit->point : cam.on_view_plane(c, s_.input.drag_rect, p.centre->point);
  p.end = end;
  p.end_on_surface = hit.has_value();
  // Once the wheel has set the radius in this drag, it keeps it.
  if (p.wheel_radius) return;
  // Zoomed out, a mean edge is a pixel or two and a short drag reached ten
  // of them (15 px gave 11 mean edges on the 557K bunny): below 12 px per
  // mean edge on screen the drag counts 12 px per mean edge instead, so the
  // first few mean edges, where the paper's picks lie, take a real drag.
  const double e = s_.doc.mean_edge();
  const glm::vec2 at = cam.project(p.centre->point, s_.input.drag_rect);
  const double px_per_edge =
      e > 0 ? double(glm::length(cam.project(p.centre->point + cam.right() * e, s_.input.drag_rect) - at)) : 0;
  const double world = glm::length(end - p.centre->point);
  if (px_per_edge > 0 && px_per_edge < kPickPixelsPerEdge) {
    set_pick_radius(std::min(world, double(glm::length(c - at)) / kPickPixelsPerEdge * e));
  } else {
    set_pick_radius(world);
  }
}

void Viewer::set_pick_radius(double radius) {
  PickState& p = s_.pick;
  if (radius == p.radius) return;
  p.radius = radius;
  if (radius <= 0) {
    p.estimate.reset();
    set_highlight({});
    return;
  }
  try {
    const glm::dvec3& b = p.centre->bary;
    p.estimate = s_.doc.estimate_on_face(p.pane, p.centre->face, Vec3(b.x, b.y, b.z), radius);
    p.error.clear();
    set_highlight(p.estimate->vertices);
  } catch (const Error& e) {
    p.estimate.reset();
    p.error = e.what();
  }
}

void Viewer::commit_pick() {
  PickState& p = s_.pick;
  p.dragging = false;
  if (!p.centre) return;
  const glm::dvec3& c = p.centre->point;
  const double e0 = s_.doc.edge_unit();
  const double r8 = s_.doc.smallest_pick_radius(p.pane, Vec3(c.x, c.y, c.z));
  PickOutcome outcome = s_.doc.apply_pick(p.radius, p.estimate ? &*p.estimate : nullptr);
  std::string taken;
  if (outcome == PickOutcome::NoSigmaS && r8 > 0) {
    // Dragged, but not far enough to reach a vertex: the smallest radius
    // that reaches 8 instead of nothing.
    try {
      const glm::dvec3& b = p.centre->bary;
      p.radius = r8;
      p.estimate = s_.doc.estimate_on_face(p.pane, p.centre->face, Vec3(b.x, b.y, b.z), r8);
      set_highlight(p.estimate->vertices);
      outcome = s_.doc.apply_pick(p.radius, &*p.estimate);
      char buf[120];
      std::snprintf(buf, sizeof buf, " (the drag reached no vertex: took r = %.4g, %.2f e, the smallest reaching 8)",
                    r8, r8 / e0);
      taken = buf;
    } catch (const Error&) {
    }
  }
  switch (outcome) {
    case PickOutcome::NoRadius: {
      char buf[160];
      std::snprintf(buf, sizeof buf, "; the smallest radius reaching 8 vertices here is %.4g (%.2f e)", r8, r8 / e0);
      set_status(p.error.empty() ? "Pick: drag outward from the centre to set a radius; parameters unchanged" +
                                       std::string(r8 > 0 ? buf : "")
                                 : "Pick: " + p.error, true);
      return;
    }
    case PickOutcome::NoSigmaS:
      set_status("Pick: no vertices within the radius, so no σs; drag further. Parameters unchanged", true);
      return;
    case PickOutcome::Applied: break;
  }
  char buf[240];
  const MethodParams& m = s_.doc.method();
  const double e = e0;
  if (m.method && !m.method->pick_radius_option.empty())
    std::snprintf(buf, sizeof buf, "Picked for %s: spatial σ = %.3g mean edges (the radius); σs of the pick %.5g",
                  m.name().c_str(), p.radius / e, p.estimate->sigma_s);
  else if (!m.is("bilateral"))
    std::snprintf(buf, sizeof buf, "Picked: σs = %.5g (%zu vertices); %s has no spatial scale to set",
                  p.estimate->sigma_s, p.estimate->neighbours, method_cli_name(m).c_str());
  else
    std::snprintf(buf, sizeof buf, "Picked: σc = %.5g, σs = %.5g, ρ = 2σc = %.5g (%zu vertices)%s",
                  s_.doc.params().sigma_c, s_.doc.params().sigma_s, s_.doc.params().rho, p.estimate->neighbours,
                  s_.doc.params().adaptive ? " (adaptive mode is on and ignores them)" : "");
  set_status(buf + taken);
}

void Viewer::set_highlight(const std::vector<int>& vertices) {
  s_.pick.highlighted = vertices;
  s_.pick.highlight_on = !vertices.empty();
  refresh_highlight();
}

// The selection as a lighter tint (readable over every overlay), the pick's
// vertices at full strength.
void Viewer::refresh_highlight() {
  s_.scene.highlight.assign(s_.doc.n_vertices(), 0);
  const std::vector<char>& sel = s_.doc.selection();
  for (std::size_t v = 0; v < sel.size() && v < s_.scene.highlight.size(); ++v)
    if (sel[v]) s_.scene.highlight[std::size_t(s_.doc.slot_of(int(v)))] = 120;
  for (int v : s_.pick.highlighted)
    if (v >= 0 && std::size_t(v) < s_.scene.highlight.size()) s_.scene.highlight[std::size_t(s_.doc.slot_of(v))] = 255;
  s_.scene.dirty_highlight = true;
}

void Viewer::handle_key(int key, int mods) {
  ImGuiIO& io = ImGui::GetIO();
  const bool ctrl = (mods & GLFW_MOD_CONTROL) != 0, shift = (mods & GLFW_MOD_SHIFT) != 0;
  // Quit works everywhere, even over a dialog.
  if (ctrl && key == GLFW_KEY_Q) {
    request_quit();
    return;
  }
  if (key == GLFW_KEY_ENTER || key == GLFW_KEY_KP_ENTER) s_.input.key_enter = true;
  if (key == GLFW_KEY_ESCAPE) s_.input.key_escape = true;
  if (ctrl && key == GLFW_KEY_S) s_.input.key_save = true;
  // Screenshots work over dialogs too (to document them), but not while typing.
  if (key == GLFW_KEY_F12 && !io.WantTextInput) {
    s_.shot.requested = true;
    return;
  }
  if (io.WantCaptureKeyboard || !s_.dialog.open_dialog.empty()) return;  // a text field or dialog has the keyboard
  if (ctrl) {
    switch (key) {
      case GLFW_KEY_Z: shift ? redo() : undo(); break;
      case GLFW_KEY_Y: redo(); break;
      case GLFW_KEY_S: s_.dialog.popup_to_open = "Save mesh"; break;
      case GLFW_KEY_O: s_.dialog.popup_to_open = "Open mesh"; break;
      default: break;
    }
    return;
  }
  switch (key) {
    case GLFW_KEY_SPACE:
      if (s_.work.job) set_status("Busy: a step is already running");
      else start_step();
      break;
    case GLFW_KEY_F: fit_view(); break;
    case GLFW_KEY_P: s_.pick.mode = !s_.pick.mode; break;
    case GLFW_KEY_B:
      s_.brush.on = !s_.brush.on;
      if (s_.brush.on) s_.brush.lasso = false;
      set_status(s_.brush.on ? "Brush: drag on the surface to select, Ctrl+drag to deselect (B: off)" : "Brush off");
      break;
    case GLFW_KEY_L:
      s_.brush.lasso = !s_.brush.lasso;
      if (s_.brush.lasso) s_.brush.on = false;
      set_status(s_.brush.lasso ? "Lasso: drag around what to select, Ctrl+drag to deselect (L: off)" : "Lasso off");
      break;
    case GLFW_KEY_TAB: s_.view.show_ui = !s_.view.show_ui; break;
    case GLFW_KEY_ESCAPE: stop_work(); break;
    default: break;
  }
}

}  // namespace bmd::viewer
