// The document: meshes, history, parameters, pick. Everything here runs on
// the frame loop's thread; the workers only hand in finished results.
#include "document.h"

#include "core/errors.h"

#include <algorithm>
#include <string>

namespace bmd::viewer {

void Document::adopt(LoadResult&& r) {
  original_ = r.mesh;
  *current_ = std::move(r.mesh);
  topology_ = std::move(r.topology);
  work_ = std::move(r.work);
  workspace_ = std::move(r.workspace);
  triangles_ = std::move(r.triangles);
  slot_of_ = slots_of_vertices(*topology_);
  before_ = r.arrays;
  after_ = std::move(r.arrays);
  report_ = std::move(r.report);
  std::error_code ec;
  path_ = std::filesystem::absolute(r.path, ec);
  has_mesh_ = true;
  iteration_ = 0;
  undo_.clear();
  redo_.clear();
  last_stats_.reset();
  mean_edge_ = mean_edge_length(*current_);
  MeshSummary sum = summarize(*current_);
  bbox_min_ = sum.bbox_min;
  bbox_max_ = sum.bbox_max;
  positions_hash_ = saved_hash_ = bmd::positions_hash(*current_);
  saved_iteration_ = -1;
  saved_path_.clear();
  steps_.clear();
  default_parameters();
  changes_ = DocumentChanges{};
  changes_.mesh = true;
}

void Document::default_parameters() {
  // The core's one default rule (bilateral.h), as `bmd denoise` uses it, in
  // model units so the panel shows numbers; a mesh without edge lengths gets
  // the rule for a unit edge.
  params = resolve_params(BilateralParams{}, mean_edge_ > 0 ? mean_edge_ : 1.0);
}

bool Document::can_step(std::string& why) const {
  if (!has_mesh_) {
    why = "no mesh";
    return false;
  }
  if (!params.adaptive && (!(params.sigma_c > 0) || !(params.sigma_s > 0))) {
    why = "σc and σs must be > 0";
    return false;
  }
  return true;
}

Snapshot Document::snapshot_current() const { return {positions(*current_), after_.curvature, iteration_, steps_, last_stats_}; }

void Document::push_undo(Snapshot snap) {
  undo_.push_back(std::move(snap));
  // Bounded history: drop the oldest entries beyond the count or byte budget.
  std::size_t bytes = history_bytes();
  while (undo_.size() > 1 && (undo_.size() > budget_.max_entries || bytes > budget_.max_bytes)) {
    bytes -= undo_.front().bytes();
    undo_.pop_front();
  }
}

std::size_t Document::history_bytes() const {
  std::size_t bytes = 0;
  for (const auto& e : undo_) bytes += e.bytes();
  return bytes;
}

void Document::set_budget(HistoryBudget b) { budget_ = b; }

void Document::apply_step_geometry(StepResult&& r) {
  push_undo({std::move(r.before), after_.curvature, iteration_, steps_, last_stats_});
  redo_.clear();
  steps_.push_back(r.params);
  // The two meshes trade places: the stepped one becomes current, the old
  // current is the next step's work mesh (which refreshes its positions).
  work_ = std::move(current_);
  current_ = std::move(r.mesh);
  after_.positions = std::move(r.arrays.positions);
  after_.normals = std::move(r.arrays.normals);
  last_stats_ = r.stats;
  ++iteration_;
  positions_hash_ = r.positions_hash;
  changes_.after_geometry = true;
}

void Document::apply_step_curvature(std::vector<float>&& curvature) {
  after_.curvature = std::move(curvature);
  changes_.after_curvature = true;
}

// Makes a history entry the current state (its curvature was kept with it).
void Document::restore(Snapshot&& snap) {
  set_positions(*current_, snap.positions);
  compute_arrays(*current_, after_, false, topology_.get(), NormalSource::Mesh);
  after_.curvature = std::move(snap.curvature);
  iteration_ = snap.iteration;
  steps_ = std::move(snap.steps);
  last_stats_ = snap.stats;
  positions_hash_ = bmd::positions_hash(*current_);
  changes_.after_geometry = changes_.after_curvature = true;
}

bool Document::undo() {
  if (undo_.empty()) return false;
  redo_.push_back(snapshot_current());
  Snapshot snap = std::move(undo_.back());
  undo_.pop_back();
  restore(std::move(snap));
  return true;
}

bool Document::redo() {
  if (redo_.empty()) return false;
  undo_.push_back(snapshot_current());
  Snapshot snap = std::move(redo_.back());
  redo_.pop_back();
  restore(std::move(snap));
  return true;
}

bool Document::reset() {
  if (!has_mesh_ || (iteration_ == 0 && positions_hash_ == bmd::positions_hash(original_))) return false;
  push_undo(snapshot_current());
  redo_.clear();
  *current_ = original_;
  after_ = before_;
  iteration_ = 0;
  steps_.clear();
  last_stats_.reset();
  positions_hash_ = bmd::positions_hash(*current_);
  changes_.after_geometry = changes_.after_curvature = true;
  return true;
}

void Document::save(const std::filesystem::path& path, bool overwrite) {
  SaveOptions so;
  so.overwrite = overwrite;
  save_mesh(*current_, path, so);
  saved_hash_ = positions_hash_;
  saved_iteration_ = iteration_;
  std::error_code ec;
  saved_path_ = std::filesystem::absolute(path, ec);
}

bool Document::last_step_too_large() const {
  if (!last_stats_ || steps_.empty() || steps_.back().adaptive) return false;
  const BilateralParams p = resolve_params(steps_.back(), mean_edge_ > 0 ? mean_edge_ : 1.0);
  return last_stats_->max_displacement > 0.5 * p.rho;
}

EstimatedParams Document::estimate_on_face(Slot s, int face, const Vec3& barycentric, double radius) const {
  return estimate_parameters(mesh(s), face, barycentric, radius);
}

PickOutcome Document::apply_pick(double radius, const EstimatedParams* estimate) {
  if (!(radius > 0) || !estimate) return PickOutcome::NoRadius;
  if (!(estimate->sigma_s > 0)) return PickOutcome::NoSigmaS;
  params = estimate->to_params(params);  // sigma_c = the radius, rho = 2 sigma_c
  return PickOutcome::Applied;
}

EstimatedParams Document::pick_vertex(int v, double radius) {
  if (v < 0 || std::size_t(v) >= current_->n_vertices())
    throw InvalidArgument("--pick " + std::to_string(v) + ": the mesh has only " +
                          std::to_string(current_->n_vertices()) + " vertices");
  EstimatedParams est = estimate_parameters(*current_, v, radius);
  if (apply_pick(radius, &est) != PickOutcome::Applied)
    throw InvalidArgument("--radius " + std::to_string(radius) + ": no vertices within it, so no sigma_s");
  return est;
}

DocumentChanges Document::take_changes() {
  DocumentChanges c = changes_;
  changes_ = DocumentChanges{};
  return c;
}

}  // namespace bmd::viewer
