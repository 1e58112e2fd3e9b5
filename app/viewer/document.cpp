// The document: meshes, panes, history, parameters, pick. Everything here
// runs on the frame loop's thread; the workers only hand in finished results.
#include "document.h"

#include "core/errors.h"
#include "core/volume.h"

#include <algorithm>
#include <cstdio>
#include <cmath>
#include <span>
#include <string>

namespace bmd::viewer {

void Document::adopt(LoadResult&& r) {
  original_ = std::move(r.mesh);
  topology_ = std::move(r.topology);
  slot_of_ = slots_of_vertices(*topology_);
  loaded_arrays_ = std::make_shared<VertexArrays>(std::move(r.arrays));
  report_ = std::move(r.report);
  attributes_ = std::move(r.attributes);
  texture_ = std::move(r.texture);
  // A new mesh: no region file, and the selection its file carries (a PLY
  // vertex property `selected`; split copies follow their file vertex).
  selection_.assign(original_->n_vertices(), 0);
  // A welded duplicate (on no face) passes its bit to the vertex it is welded to.
  if (attributes_.selected.size() == attributes_.file_vertices && attributes_.mesh_vertices() == selection_.size()) {
    const auto& w = attributes_.weld_to;
    for (std::size_t i = 0; i < attributes_.file_vertices; ++i)
      if (attributes_.selected[i]) selection_[w.empty() ? i : std::size_t(w[i])] = 1;
    for (std::size_t k = 0; k < attributes_.copy_of.size(); ++k)
      selection_[attributes_.file_vertices + k] = selection_[std::size_t(attributes_.copy_of[k])];
  }
  ++selection_version_;
  saved_selection_version_ = selection_version_;  // what the file gave is saved
  region_file_.clear();
  region_.enabled = false;
  std::error_code ec;
  path_ = std::filesystem::absolute(r.path, ec);
  has_mesh_ = true;
  mean_edge_ = mean_edge_length(*original_);
  volume0_ = signed_volume(*original_).volume;
  flipped_ = false;
  MeshSummary sum = summarize(*original_);
  bbox_min_ = sum.bbox_min;
  bbox_max_ = sum.bbox_max;
  const std::uint64_t hash = bmd::positions_hash(*original_);
  // Both panes show the loaded mesh itself; the first step of a pane makes
  // its own copy (step_mesh), the first step's stepper its neighbour lists.
  for (Pane& p : panes_) {
    p = Pane{};
    p.current = original_;
    p.arrays = loaded_arrays_;
    p.positions_hash = p.saved_hash = hash;
  }
  panes_[int(PaneId::A)].method.method = nullptr;
  default_parameters(PaneId::A);
  default_parameters(PaneId::B);
  active_ = PaneId::B;
  lent_[0].reset();
  lent_[1].reset();
  changes_ = DocumentChanges{};
  changes_.mesh = true;
}

void Document::default_parameters() { default_parameters(active_); }

void Document::default_parameters(PaneId s) {
  // The core's one default rule (bilateral.h), as `bmd denoise` uses it, in
  // model units so the panel shows numbers; a mesh without edge lengths gets
  // the rule for a unit edge. The other methods' defaults are their structs'.
  MethodParams& m = method(s);
  const MethodInfo* kind = m.method;
  m = MethodParams{};
  m.method = kind;
  m.bilateral = resolve_params(BilateralParams{}, mean_edge_ > 0 ? mean_edge_ : 1.0);
}

bool Document::can_step(std::string& why) const {
  if (!has_mesh_) {
    why = "no mesh";
    return false;
  }
  const MethodParams& m = method();
  if (m.as_loaded()) {
    why = "this pane shows the mesh as loaded: choose a method for it";
    return false;
  }
  if (m.is("bilateral") && !m.bilateral.adaptive &&
      (!(m.bilateral.sigma_c > 0) || !(m.bilateral.sigma_s > 0))) {
    why = "σc and σs must be > 0";
    return false;
  }
  return true;
}

std::shared_ptr<Mesh> Document::step_mesh() {
  Pane& p = active_pane();
  if (stepping(active_)) throw InvalidArgument("a step is already moving this pane's vertices");
  lent_[int(active_)] = std::move(p.current);  // the pane's pointer is null from here
  return lent_[int(active_)] == original_ ? nullptr : lent_[int(active_)];
}

void Document::end_step(PaneId s) {
  if (lent_[int(s)]) panes_[int(s)].current = std::move(lent_[int(s)]);  // lent_ is null after the move
}

bool Document::drop_pending_undo(PaneId s) {
  Pane& p = panes_[int(s)];
  if (!pending_undo(s)) return false;
  // Every entry is stored against the state after it: without the newest,
  // none of the older ones can be restored.
  p.undo.clear();
  return true;
}

bool Document::pending_undo(PaneId s) const {
  const auto& u = panes_[int(s)].undo;
  return std::any_of(u.begin(), u.end(), [](const Snapshot& e) { return e.pending; });
}

std::shared_ptr<MethodStepper> Document::stepper() {
  Pane& p = active_pane();
  if (!p.stepper) p.stepper = std::make_shared<MethodStepper>(topology_);
  return p.stepper;
}

namespace {

// The coordinates of a mesh as one array of doubles (OpenMesh keeps its
// points contiguous: 3 doubles each).
std::span<const double> coordinates(const Mesh& m) {  // never through the non-const property access
  return {m.points()->data(), 3 * m.n_vertices()};
}
std::span<double> writable_coordinates(Mesh& m) {
  auto& points = m.property(m.points_pph()).data_vector();
  return {points.data()->data(), 3 * points.size()};
}

std::vector<float> unpack_curvature(const PackedArray& p) {
  std::vector<float> c(p.words);
  unpack_floats(p, c);
  return c;
}

}  // namespace

Mesh& Document::writable_current(Pane& p) {
  // The copy has the original's positions, so a delta against the current
  // state still applies to it.
  if (p.current == original_) p.current = std::make_shared<Mesh>(*original_);
  return *p.current;
}

void Document::enforce_budget(Pane& p) {
  // The oldest undo entries go first, then the redo entries farthest away;
  // nothing is kept over the budget, not even the newest entry.
  std::size_t bytes = 0;
  for (const auto& e : p.undo) bytes += e.bytes();
  for (const auto& e : p.redo) bytes += e.bytes();
  while (p.undo.size() > budget_.max_entries || (bytes > budget_.max_bytes && !(p.undo.empty() && p.redo.empty()))) {
    if (!p.undo.empty()) {
      bytes -= p.undo.front().bytes();
      p.undo.pop_front();
    } else {
      bytes -= p.redo.front().bytes();
      p.redo.erase(p.redo.begin());
    }
    ++p.history_dropped;
  }
}

std::size_t Document::history_bytes() const {
  std::size_t bytes = 0;
  for (const auto& e : pane().undo) bytes += e.bytes();
  for (const auto& e : pane().redo) bytes += e.bytes();
  return bytes;
}

void Document::set_budget(HistoryBudget b) {
  budget_ = b;
  for (Pane& p : panes_) enforce_budget(p);
}

void Document::apply_step_geometry(PaneId s, StepResult&& r) {
  Pane& p = panes_[int(s)];
  {
    // The positions follow from the job (apply_step_undo).
    Snapshot e{{}, pack_floats(p.arrays->curvature), p.iteration, p.steps, p.last_stats};
    e.pending = true;
    p.redo.clear();
    p.undo.push_back(std::move(e));
    enforce_budget(p);
  }
  p.steps.push_back(r.params);
  if (p.records.size() > std::size_t(p.iteration) + 1) p.records.resize(std::size_t(p.iteration) + 1);  // the redo branch's
  // The step wrote the pane's own mesh in place, or made it (step_mesh).
  p.current = std::move(r.mesh);
  lent_[int(s)] = nullptr;
  // Arrays of its own; the old curvature stays until the step's arrives.
  auto arrays = std::make_shared<VertexArrays>();
  arrays->positions = std::move(r.arrays.positions);
  arrays->normals = std::move(r.arrays.normals);
  arrays->curvature = p.arrays->curvature;
  p.arrays = std::move(arrays);
  p.last_stats = r.stats;
  ++p.iteration;
  p.positions_hash = r.positions_hash;
  changes_.geometry[int(s)] = true;
}

void Document::apply_step_undo(PaneId s, PackedArray&& before_packed) {
  Pane& p = panes_[int(s)];
  // The step's entry: the newest pending one, unless the budget dropped it.
  for (auto e = p.undo.rbegin(); e != p.undo.rend(); ++e)
    if (e->pending) {
      e->positions = std::move(before_packed);
      e->pending = false;
      enforce_budget(p);
      return;
    }
}

void Document::apply_step_curvature(PaneId s, std::vector<float>&& curvature) {
  Pane& p = panes_[int(s)];
  // The step's arrays are the pane's own unless it was reset or swapped
  // meanwhile (the frame loop refuses both while a step runs).
  if (p.arrays == loaded_arrays_ || p.arrays == panes_[1 - int(s)].arrays) p.arrays = std::make_shared<VertexArrays>(*p.arrays);
  p.arrays->curvature = std::move(curvature);
  changes_.curvature[int(s)] = true;
}

bool Document::last_step_too_large() const {
  const Pane& p = pane();
  if (!p.last_stats || p.steps.empty() || !p.steps.back().is("bilateral") ||
      p.steps.back().bilateral.adaptive)
    return false;
  const BilateralParams b = resolve_params(p.steps.back().bilateral, mean_edge_ > 0 ? mean_edge_ : 1.0);
  return p.last_stats->max_displacement > 0.5 * b.rho;
}

Snapshot Document::restore(PaneId s, Snapshot&& snap) {
  Pane& p = panes_[int(s)];
  // The entry that leads back: the same positions delta, the pane's present curvature.
  Snapshot back{std::move(snap.positions), pack_floats(p.arrays->curvature), p.iteration, p.steps, p.last_stats};
  const std::span<const double> now = coordinates(*p.current);
  Mesh& m = writable_current(p);
  unpack_doubles(back.positions, now, writable_coordinates(m));  // in place when `now` is m's own
  auto arrays = std::make_shared<VertexArrays>();
  compute_arrays(m, *arrays, false, topology_.get(), NormalSource::Mesh);
  arrays->curvature = unpack_curvature(snap.curvature);
  p.arrays = std::move(arrays);
  p.iteration = snap.iteration;
  p.steps = std::move(snap.steps);
  p.last_stats = snap.stats;
  p.positions_hash = bmd::positions_hash(m);
  changes_.geometry[int(s)] = changes_.curvature[int(s)] = true;
  return back;
}

void Document::flip_orientation() {
  if (!has_mesh_) return;
  Pane& p = active_pane();
  p.redo.clear();
  Snapshot e;
  e.flip = true;
  p.undo.push_back(std::move(e));
  // The redo branch's judgements go with it, as after a step.
  if (p.records.size() > std::size_t(p.iteration) + 1) p.records.resize(std::size_t(p.iteration) + 1);
  enforce_budget(p);
  turn_orientation();
}

void Document::turn_orientation() {
  flipped_ = !flipped_;
  // Front faces and the curvature's colours change on both panes.
  for (int i = 0; i < 2; ++i) changes_.geometry[i] = changes_.curvature[i] = true;
}

bool Document::undo() {
  Pane& p = active_pane();
  if (p.undo.empty() || stepping(active_) || pending_undo(active_)) return false;
  Snapshot snap = std::move(p.undo.back());
  p.undo.pop_back();
  if (snap.flip) {
    turn_orientation();
    p.redo.push_back(std::move(snap));
  } else {
    p.redo.push_back(restore(active_, std::move(snap)));
  }
  enforce_budget(p);
  return true;
}

bool Document::redo() {
  Pane& p = active_pane();
  if (p.redo.empty() || stepping(active_) || pending_undo(active_)) return false;
  Snapshot snap = std::move(p.redo.back());
  p.redo.pop_back();
  if (snap.flip) {
    turn_orientation();
    p.undo.push_back(std::move(snap));
  } else {
    p.undo.push_back(restore(active_, std::move(snap)));
  }
  enforce_budget(p);
  return true;
}

bool Document::reset() {
  Pane& p = active_pane();
  if (!has_mesh_ || stepping(active_) || pending_undo(active_) || (p.iteration == 0 && p.positions_hash == bmd::positions_hash(*original_)))
    return false;
  p.redo.clear();
  p.undo.push_back({pack_doubles(coordinates(*p.current), coordinates(*original_)), pack_floats(p.arrays->curvature),
                    p.iteration, p.steps, p.last_stats});
  enforce_budget(p);
  // The pane shows the loaded mesh itself again; its own copy goes (the
  // next step or undo copies it again).
  p.current = original_;
  p.arrays = loaded_arrays_;
  p.iteration = 0;
  p.steps.clear();
  p.last_stats.reset();
  p.positions_hash = bmd::positions_hash(*p.current);
  changes_.geometry[int(active_)] = changes_.curvature[int(active_)] = true;
  return true;
}

bool Document::restore_pinned() {
  Pane& p = active_pane();
  if (!has_mesh_ || !p.pinned || stepping(active_) || pending_undo(active_)) return false;
  const Snapshot& pin = p.pinned->state;
  const std::span<const double> base = coordinates(*original_);
  std::vector<double> target(base.size());
  unpack_doubles(pin.positions, base, target);
  Mesh& m = writable_current(p);
  const std::span<double> now = writable_coordinates(m);
  if (std::equal(now.begin(), now.end(), target.begin()) && p.iteration == pin.iteration) return false;
  p.redo.clear();
  p.undo.push_back({pack_doubles(now, target), pack_floats(p.arrays->curvature), p.iteration, p.steps, p.last_stats});
  std::copy(target.begin(), target.end(), now.begin());
  auto arrays = std::make_shared<VertexArrays>();
  compute_arrays(m, *arrays, false, topology_.get(), NormalSource::Mesh);
  arrays->curvature = unpack_curvature(pin.curvature);
  p.arrays = std::move(arrays);
  p.iteration = pin.iteration;
  p.steps = pin.steps;
  p.last_stats = pin.stats;
  p.positions_hash = bmd::positions_hash(m);
  changes_.geometry[int(active_)] = changes_.curvature[int(active_)] = true;
  enforce_budget(p);
  return true;
}

void Document::swap_panes() {
  std::swap(panes_[0], panes_[1]);
  std::swap(lent_[0], lent_[1]);  // a lent mesh follows its pane
  active_ = active_ == PaneId::A ? PaneId::B : PaneId::A;
  for (int i = 0; i < 2; ++i) changes_.geometry[i] = changes_.curvature[i] = true;
}

void Document::copy_parameters_to_other() {
  const PaneId other = active_ == PaneId::A ? PaneId::B : PaneId::A;
  panes_[int(other)].method = panes_[int(active_)].method;
}

std::string Document::save_loss(const std::filesystem::path& path) const {
  try {
    const std::string fmt = mesh_format_of(path);
    std::string loss = conversion_loss(attributes_, fmt);
    const bool had = std::find(attributes_.carried.begin(), attributes_.carried.end(), "a selection") !=
                     attributes_.carried.end();
    if (std::string sel = selection_loss(&selection_, fmt); !had && !sel.empty())
      loss += (loss.empty() ? "" : "; ") + sel;
    return loss;
  } catch (const IoError&) {
    return {};  // an unknown extension: the save itself says so
  }
}

std::vector<std::string> Document::save(const std::filesystem::path& path, bool overwrite,
                                        std::vector<std::string> comment) {
  Pane& p = active_pane();
  // A step writes the pane's mesh in place: half a step must not be saved.
  if (stepping(active_))
    throw InvalidArgument(path.string() + ": not saved: a step is moving this pane's vertices; save once it is done");
  SaveOptions so;
  so.overwrite = overwrite;
  so.comment = std::move(comment);
  so.attributes = &attributes_;
  so.reverse_faces = flipped_;
  // The selection goes with the mesh where the format holds it (PLY), also
  // when it was cleared in a file that had one.
  const bool had = std::find(attributes_.carried.begin(), attributes_.carried.end(), "a selection") !=
                   attributes_.carried.end();
  if (had || selected_count() > 0) so.selection = &selection_;
  SaveReport r = save_mesh(*p.current, path, so);
  if (mesh_format_of(path) == "ply") saved_selection_version_ = selection_version_;
  p.saved_hash = p.positions_hash;
  p.saved_flipped = flipped_;
  p.saved_iteration = p.iteration;
  std::error_code ec;
  p.saved_path = std::filesystem::absolute(path, ec);
  return r.notes;
}

EstimatedParams Document::estimate_on_face(PaneId s, int face, const Vec3& barycentric, double radius) const {
  if (stepping(s)) throw InvalidArgument("a step is moving this pane's vertices: pick once it is done");
  return estimate_parameters(*mesh(s), face, barycentric, radius);
}

PickOutcome Document::apply_pick(double radius, const EstimatedParams* estimate) {
  if (!(radius > 0) || !estimate) return PickOutcome::NoRadius;
  MethodParams& m = method();
  const double e = mean_edge_ > 0 ? mean_edge_ : 1.0;
  // The radius is a spatial scale for the methods that have one.
  if (m.method && !m.method->pick_radius_option.empty()) m.own().set(m.method->pick_radius_option, radius / e);
  if (!(estimate->sigma_s > 0)) return PickOutcome::NoSigmaS;
  m.bilateral = estimate->to_params(m.bilateral);  // sigma_c = the radius, rho = 2 sigma_c
  return PickOutcome::Applied;
}

double Document::smallest_pick_radius(PaneId s, const Vec3& centre, std::size_t k) const {
  if (stepping(s)) return 0;  // its positions are being written
  const Mesh& m = *mesh(s);
  std::vector<double> d;
  d.reserve(m.n_vertices());
  for (auto v : m.vertices())
    if (!m.is_isolated(v)) d.push_back((m.point(v) - centre).norm());
  if (k == 0 || d.size() < k) return 0;
  std::nth_element(d.begin(), d.begin() + long(k - 1), d.end());
  // Just past the k-th distance: the estimate counts vertices strictly within.
  return std::nextafter(d[k - 1] * (1 + 1e-12), HUGE_VAL);
}

EstimatedParams Document::pick_vertex(int v, double radius) {
  if (stepping(active_)) throw InvalidArgument("--pick: a step is moving this pane's vertices");
  const Mesh& m = *mesh(active_);
  if (v < 0 || std::size_t(v) >= m.n_vertices())
    throw InvalidArgument("--pick " + std::to_string(v) + ": the mesh has only " + std::to_string(m.n_vertices()) +
                          " vertices");
  char r[32];
  std::snprintf(r, sizeof r, "%.17g", radius);
  // The pick sets rho = 2 sigma_c = 2 radius: refused here, as bmd refuses it, not at the first step.
  if (!(radius > 0) || !std::isfinite(2 * radius))
    throw InvalidArgument(std::string("--radius ") + r + ": rho = 2 x radius must be a finite number > 0");
  EstimatedParams est = estimate_parameters(m, v, radius);
  if (apply_pick(radius, &est) != PickOutcome::Applied)
    throw InvalidArgument(std::string("--radius ") + r + ": no vertices within it, so no sigma_s");
  return est;
}

bool Document::needs_judgement(PaneId s, bool overlays) const {
  const Pane& p = panes_[int(s)];
  const std::size_t i = std::size_t(p.iteration);
  if (i >= p.records.size() || p.records[i].iteration != p.iteration) return true;
  return overlays && (!p.judged_overlays || p.judged_hash != p.positions_hash);
}

void Document::set_judgement(PaneId s, int iteration, std::uint64_t positions_hash, Judgement&& j) {
  Pane& p = panes_[int(s)];
  if (iteration != p.iteration || positions_hash != p.positions_hash) return;  // stale
  if (p.records.size() <= std::size_t(iteration)) {
    IterationRecord none;
    none.iteration = -1;
    p.records.resize(std::size_t(iteration) + 1, none);
  }
  p.records[std::size_t(iteration)] = j.record;
  p.intersecting_faces = std::move(j.intersecting_faces);
  p.face_error_deg = std::move(j.face_error_deg);
  p.judged_hash = positions_hash;
  p.judged_overlays = true;
  changes_.judged[int(s)] = true;
  const bool by_theta = std::isfinite(j.record.theta_deg);
  const double score = by_theta ? j.record.theta_deg : j.record.estimate;
  if (!std::isfinite(score) || stepping(s)) return;
  if (p.pinned && (p.pinned->by_theta > by_theta || (p.pinned->by_theta == by_theta && p.pinned->score <= score)))
    return;
  p.pinned = PinnedBest{Snapshot{pack_doubles(coordinates(*p.current), coordinates(*original_)),
                                 pack_floats(p.arrays->curvature), p.iteration, p.steps, p.last_stats},
                        score, by_theta};
}

void Document::clear_judgements() {
  for (Pane& p : panes_) {
    p.records.clear();
    p.intersecting_faces.clear();
    p.face_error_deg.clear();
    p.judged_overlays = false;
    p.pinned.reset();
  }
}

std::vector<IterationRecord> Document::records(PaneId s) const {
  const Pane& p = panes_[int(s)];
  std::vector<IterationRecord> out;
  for (std::size_t i = 0; i < p.records.size() && i <= std::size_t(p.iteration); ++i)
    if (p.records[i].iteration == int(i)) out.push_back(p.records[i]);
  return out;
}

const std::vector<std::uint8_t>* Document::crossing_faces(PaneId s) const {
  const Pane& p = panes_[int(s)];
  if (stepping(s) || !p.judged_overlays || p.judged_hash != p.positions_hash ||
      p.intersecting_faces.size() != p.current->n_faces())
    return nullptr;
  return &p.intersecting_faces;
}

std::vector<BufferBytes> Document::buffers() const {
  auto vec = [](const auto& v) { return v.capacity() * sizeof(v[0]); };
  auto arrays = [&](const VertexArrays& a) { return vec(a.positions) + vec(a.normals) + vec(a.curvature); };
  // Arrays shared with the loaded ones (or A's) are counted there.
  auto own_arrays = [&](int i) {
    const auto& a = panes_[i].arrays;
    return a == loaded_arrays_ || (i == 1 && a == panes_[0].arrays) ? std::size_t(0) : arrays(*a);
  };
  std::vector<BufferBytes> out;
  out.push_back({"mesh_as_loaded", mesh_bytes(*original_)});
  const char* names[2] = {"a", "b"};
  for (int i = 0; i < 2; ++i) {
    const Pane& p = panes_[i];
    const std::string n = names[i];
    // A pane that still shows the loaded mesh holds no mesh of its own; one
    // lent to a step job is still the pane's (counting its size only).
    const Mesh* own = lent_[i] ? lent_[i].get() : p.current.get();
    out.push_back({"pane_" + n + "_mesh", own && own != original_.get() ? mesh_bytes(*own) : 0});
    out.push_back({"pane_" + n + "_render_arrays", own_arrays(i)});
    std::size_t h = 0;
    for (const auto& e : p.undo) h += e.bytes();
    for (const auto& e : p.redo) h += e.bytes();
    out.push_back({"pane_" + n + "_history", h});
    out.push_back({"pane_" + n + "_judge_overlays", vec(p.intersecting_faces) + vec(p.face_error_deg)});
    out.push_back({"pane_" + n + "_filter_workspace", p.stepper ? p.stepper->bytes() : 0});
  }
  out.push_back({"loaded_render_arrays", arrays(*loaded_arrays_)});
  out.push_back({"texture", texture_ ? texture_->bytes() : 0});
  out.push_back({"topology", topology_ ? topology_bytes(*topology_) : 0});
  out.push_back({"slot_of_vertex", vec(slot_of_)});
  return out;
}

DocumentChanges Document::take_changes() {
  DocumentChanges c = changes_;
  changes_ = DocumentChanges{};
  return c;
}

}  // namespace bmd::viewer
