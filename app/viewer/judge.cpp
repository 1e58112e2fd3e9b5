#include "judge.h"

#include "core/eval/self_intersections.h"
#include "core/volume.h"

#include <cmath>

namespace bmd::viewer {

Judgement judge(const Mesh& mesh, const JudgeContext& ctx, int iteration, double max_displacement, double ms) {
  Judgement j;
  IterationRecord& r = j.record;
  r.iteration = iteration;
  r.max_displacement = max_displacement;
  r.ms = ms;
  if (ctx.evaluator) {
    const ReferenceMetrics m = ctx.evaluator->evaluate(mesh);
    if (m.same_connectivity) {
      r.theta_deg = m.theta_deg;
      r.ev = m.ev;
      r.mean_vertex_distance = m.mean_vertex_distance;
      r.volume_ratio = m.volume_ratio;
      j.face_error_deg = ctx.evaluator->face_normal_error_deg(mesh);
    } else {
      r.hausdorff = m.hausdorff;
      r.mean_vertex_distance = m.surface_mean;  // the two-sided mean (a fraction of the diagonal)
    }
  }
  if (std::isnan(r.volume_ratio) && ctx.volume0 != 0) r.volume_ratio = signed_volume(mesh).volume / ctx.volume0;
  if (ctx.probe) r.probe_sigma = probe_sigma(mesh, *ctx.probe);
  if (ctx.estimator && mesh.n_vertices() == ctx.estimator->vertices()) r.estimate = ctx.estimator->evaluate(mesh).estimate;
  if (ctx.self_intersections) {
    std::vector<std::pair<int, int>> pairs;
    if (ctx.finder) {
      std::lock_guard<std::mutex> lock(ctx.finder->mutex);
      r.self_intersections = std::int64_t(ctx.finder->finder.count(mesh, &pairs));
      ctx.finder->finder.release_scratch();  // steps are seconds apart: the memory counts more
    } else {
      r.self_intersections = std::int64_t(count_self_intersections(mesh, &pairs));
    }
    j.intersecting_faces = intersecting_face_flags(mesh.n_faces(), pairs);
  }
  return j;
}

std::vector<float> face_values_to_vertices(const Mesh& mesh, const std::vector<float>& per_face) {
  std::vector<float> sum(mesh.n_vertices(), 0.f);
  std::vector<int> count(mesh.n_vertices(), 0);
  for (auto f : mesh.faces()) {
    const float v = per_face[std::size_t(f.idx())];
    if (std::isnan(v)) continue;
    for (auto vh : mesh.fv_range(f)) {
      sum[std::size_t(vh.idx())] += v;
      ++count[std::size_t(vh.idx())];
    }
  }
  for (std::size_t i = 0; i < sum.size(); ++i) sum[i] = count[i] ? sum[i] / float(count[i]) : NAN;
  return sum;
}

}  // namespace bmd::viewer
