// Choosing without a reference (auto_choose.h).
#include "core/eval/auto_choose.h"

#include "core/errors.h"
#include "core/parallel.h"
#include "core/eval/reference_free.h"
#include "core/smoothing/common.h"
#include "core/eval/recorrupted.h"
#include "core/tangential_noise.h"

#include <algorithm>
#include <array>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <span>

namespace bmd {

namespace {

// "normal-bilateral sigma-normal=0.5 normal-iterations=5": the options that
// differ from the defaults (values hold no commas: numbers and choice names).
std::string label_of(const MethodSettings& s) {
  std::string o = options_string(s);
  std::replace(o.begin(), o.end(), ',', ' ');
  std::string l = s.name();
  if (!o.empty()) {
    l += ' ';
    l += o;
  }
  return l;
}

struct Candidate {
  AutoCandidate c;
  int budget = 0;
};

// Every candidate on `mesh`, in parallel, one thread each: steps until the
// estimate has risen for `patience` steps, the score at the estimate's
// minimum (the run from the recorrupted y1 steps in lockstep with the
// input's). A method that cannot run here (a solver that cannot factorise
// degenerate geometry) is marked failed (rank infinite), not the whole search.
// `scored`: the vertices that count (empty: all), faces when all three corners do.
// `one_at_a_time`: the candidates in turn on the calling thread, each step on
// every thread (a few candidates on a big mesh, where one thread each would
// leave cores idle while the last ones run), with progress and cancel between
// steps; the results are the same either way.
void evaluate_all(const Mesh& mesh, std::span<const char> scored, const NoiseLevel& noise, NoiseModel model,
                  double tangential, const AutoParams& params, std::vector<Candidate>& cands,
                  const ProgressFn& progress, bool one_at_a_time = false) {
  const int threads = detail::resolve_threads(params.threads);
  const int step_threads = one_at_a_time ? threads : 1;
  const ReferenceFreeEstimator estimator(mesh, noise.rms);
  std::vector<char> scored_faces;
  if (!scored.empty()) {
    scored_faces.assign(mesh.n_faces(), 1);
    for (auto f : mesh.faces())
      for (auto v : mesh.fv_range(f))
        if (!scored[std::size_t(v.idx())]) scored_faces[std::size_t(f.idx())] = 0;
  }
  // Heavy tails: the bulk's level for the added noise, the impulses repaired in y2.
  const RecorruptedPair pair(mesh, added_noise_level(noise, model), params.alpha, 1, model, tangential);
  std::mutex error_mutex;
  std::exception_ptr error;
  auto run = [&](Candidate& cand, const ProgressFn& steps) {
    AutoCandidate& c = cand.c;
    c.iterations = 0;
    try {
      // The run from the input, and the one from the recorrupted y1.
      std::vector<Mesh> runs(2, mesh);
      pair.corrupt(runs[1]);
      auto value = [&] { return pair.score(runs[1], scored_faces); };
      std::vector<std::unique_ptr<MethodStepper>> steppers;
      for (Mesh& r : runs) steppers.push_back(c.settings.method()->make(r, c.settings, {}));
      c.estimate = estimator.evaluate(runs[0], scored).estimate;
      double best = value();
      for (int it = 1; it <= cand.budget; ++it) {
        for (std::size_t k = 0; k < runs.size(); ++k) steppers[k]->step(runs[k], {}, it < cand.budget, step_threads);
        detail::report(steps, float(it) / float(cand.budget));
        const double e = estimator.evaluate(runs[0], scored).estimate;
        if (e < c.estimate) {
          c.estimate = e, c.iterations = it;
          best = value();
        }
        if (it - c.iterations >= params.patience) break;
      }
      c.score = best;
    } catch (const Cancelled&) {
      throw;  // only where `steps` is given: the calling thread's loop below
    } catch (const Error& e) {
      c.estimate = c.score = std::numeric_limits<double>::infinity();
      c.label += std::string(" (failed: ") + e.what() + ")";
    } catch (...) {
      std::lock_guard<std::mutex> lock(error_mutex);
      if (!error) error = std::current_exception();
    }
  };
  if (one_at_a_time) {
    const float n = float(cands.size());
    for (std::size_t i = 0; i < cands.size(); ++i) {
      run(cands[i], detail::progress_slice(progress, float(i) / n, float(i + 1) / n));
      if (error) std::rethrow_exception(error);
    }
  } else {
    const bool finished = detail::parallel_chunks(
        cands.size(), threads, progress,
        [&](std::size_t b, std::size_t e, int) {
          for (std::size_t i = b; i < e; ++i) run(cands[i], {});
        },
        1);
    if (error) std::rethrow_exception(error);
    if (!finished) throw Cancelled();
  }
  std::stable_sort(cands.begin(), cands.end(), [](const Candidate& a, const Candidate& b) { return a.c.score < b.c.score; });
}

}  // namespace

SearchSample search_sample(const Mesh& mesh, std::size_t vertices, int patches, int margin, int around) {
  if (patches < 1) throw InvalidArgument("search sample: patches must be >= 1");
  if (margin < 0) throw InvalidArgument("search sample: margin must be >= 0");
  // Grown over the mesh's own halfedges, not a whole-mesh adjacency (at 8.9M
  // vertices that took seconds and 90 bytes per vertex for a sample of 40K).
  // The 1-ring comes in OpenMesh's circulation order and the faces in index
  // order, as the adjacency's did, so the sample is the same mesh.
  const std::size_t n = mesh.n_vertices();
  std::vector<char> in_face(n, 0);  // isolated: in no face
  for (const auto f : mesh.faces())
    for (const auto v : mesh.fv_range(f)) in_face[std::size_t(v.idx())] = 1;
  if (around >= 0 && (std::size_t(around) >= n || !in_face[std::size_t(around)]))
    throw InvalidArgument("search sample: vertex " + std::to_string(around) + " is not a vertex of a face (the mesh has " +
                          std::to_string(n) + ")");
  if (around >= 0) patches = 1;
  std::vector<int> seeds;
  for (std::size_t v = 0; v < n; ++v)
    if (in_face[v]) seeds.push_back(int(v));
  std::vector<char>().swap(in_face);
  SearchSample out;
  if (seeds.empty() || vertices >= seeds.size()) {
    out.mesh = mesh;
    out.scored_vertices = mesh.n_vertices();
    return out;
  }
  // Patches grown over the 1-ring from evenly spaced centres, each to its
  // share; a vertex taken by one patch is not taken again.
  std::vector<int> index(n, -1);
  std::vector<int> taken;
  const auto take = [&](int w) {
    index[std::size_t(w)] = int(taken.size());
    taken.push_back(w);
  };
  const std::size_t k = std::size_t(patches), share = vertices / k;
  for (std::size_t p = 0; p < k; ++p) {
    const int seed = around >= 0 ? around : seeds[(2 * p + 1) * seeds.size() / (2 * k)];
    if (index[std::size_t(seed)] >= 0) continue;
    std::vector<int> queue{seed};
    take(seed);
    std::size_t grown = 1;
    for (std::size_t q = 0; q < queue.size() && grown < share; ++q)
      for (const auto h : mesh.voh_range(mesh.vertex_handle(queue[q]))) {
        if (grown >= share) break;
        const int w = mesh.to_vertex_handle(h).idx();
        if (index[std::size_t(w)] >= 0) continue;
        take(w);
        queue.push_back(w);
        ++grown;
      }
  }
  // The margins: ring by ring around everything taken so far.
  out.scored_vertices = taken.size();
  for (int ring = 0; ring < margin; ++ring) {
    const std::size_t end = taken.size();
    for (std::size_t q = 0; q < end; ++q)
      for (const auto h : mesh.voh_range(mesh.vertex_handle(taken[q]))) {
        const int w = mesh.to_vertex_handle(h).idx();
        if (index[std::size_t(w)] < 0) take(w);
      }
  }
  out.scored.assign(taken.size(), 0);
  std::fill(out.scored.begin(), out.scored.begin() + std::ptrdiff_t(out.scored_vertices), 1);
  std::vector<Mesh::VertexHandle> vh;
  for (int v : taken) vh.push_back(out.mesh.add_vertex(mesh.point(Mesh::VertexHandle(v))));
  // The faces with every corner taken, in index order.
  std::vector<int> faces;
  for (int v : taken)
    for (const auto f : mesh.vf_range(mesh.vertex_handle(v))) faces.push_back(f.idx());
  std::sort(faces.begin(), faces.end());
  faces.erase(std::unique(faces.begin(), faces.end()), faces.end());
  for (int g : faces) {
    std::array<int, 3> c{};
    int j = 0;
    for (const auto v : mesh.fv_range(Mesh::FaceHandle(g))) c[std::size_t(j++)] = index[std::size_t(v.idx())];
    if (c[0] >= 0 && c[1] >= 0 && c[2] >= 0)
      out.mesh.add_face(vh[std::size_t(c[0])], vh[std::size_t(c[1])], vh[std::size_t(c[2])]);
  }
  return out;
}

NoiseModel ranking_for(const NoiseLevel& noise) {
  return noise.rms > 1.1 * noise.sigma ? NoiseModel::WithImpulses : NoiseModel::Gaussian;
}

double added_noise_level(const NoiseLevel& noise, NoiseModel model) {
  return model == NoiseModel::WithImpulses ? noise.sigma : noise.rms;
}

AutoResult auto_choose(const Mesh& mesh, const AutoParams& params, const ProgressFn& progress) {
  if (params.max_iterations < 1) throw InvalidArgument("max_iterations must be >= 1");
  if (params.patience < 1) throw InvalidArgument("patience must be >= 1");
  if (params.confirm < 0) throw InvalidArgument("confirm must be >= 0");
  if (params.search_vertices < kMinSearchVertices)
    throw InvalidArgument("search_vertices must be >= " + std::to_string(kMinSearchVertices));
  if (params.around_vertices < kMinSearchVertices)
    throw InvalidArgument("around_vertices must be >= " + std::to_string(kMinSearchVertices));
  if (params.around < -1 || params.around >= int(mesh.n_vertices()))
    throw InvalidArgument("around must be -1 or a vertex index below " + std::to_string(mesh.n_vertices()));
  if (params.around >= 0 && mesh.is_isolated(Mesh::VertexHandle(params.around)))
    throw InvalidArgument("vertex " + std::to_string(params.around) + " is on no face: nothing to search around");
  if (!(params.alpha > 0) || !std::isfinite(params.alpha)) throw InvalidArgument("alpha must be > 0");
  AutoResult out;
  if (params.noise_sigma > 0) {
    out.noise.sigma = out.noise.rms = params.noise_sigma;
    out.noise.mean_edge = mean_edge_length(mesh);
    out.noise.sigma_edges = out.noise.rms_edges = out.noise.sigma / out.noise.mean_edge;
  } else if (const auto nl = measured_noise_level(mesh)) {
    out.noise = *nl;
  }
  if (!(out.noise.rms > 0) || !(out.noise.mean_edge > 0))
    throw InvalidMesh("the mesh shows no noise level to choose against (no patch could be fitted)");
  out.ranking = ranking_for(out.noise);
  // Which way the score adds its noise, from the jitter of what is searched
  // (the sample's, above search_vertices: 0.5 s of one thread at 557K for the
  // whole mesh); those confirmed on the whole mesh keep the sample's model, so
  // that the confirmed and the rest are scored alike. A bulk of no noise
  // (impulses only) adds none in any direction.
  auto tangential_for = [&](const Mesh& searched) {
    out.tangential = tangential_noise_level(searched);
    out.isotropic = isotropic_noise(out.tangential, out.noise, out.ranking);
    return out.isotropic ? added_noise_level(out.noise, out.ranking) : 0.0;
  };

  std::vector<Candidate> cands;
  for (const MethodInfo& m : methods()) {
    if (!m.search_grid) continue;
    for (MethodSettings& s : m.search_grid(m, out.noise.rms_edges)) {
      Candidate c;
      c.c.settings = std::move(s);
      c.c.label = label_of(c.c.settings);
      c.budget = std::min(params.max_iterations, m.search_iterations);
      cands.push_back(std::move(c));
    }
  }
  const std::size_t size = sampled_above(params);
  const bool sampled = mesh.n_vertices() > size;
  if (!sampled) {
    evaluate_all(mesh, {}, out.noise, out.ranking, tangential_for(mesh), params, cands, progress);
  } else {
    // The grid on a sample of patches, then the best `confirm` again on the
    // whole mesh, which ranks them.
    const SearchSample sample = search_sample(mesh, size, 8, 2, params.around);
    // A patch stops at its connected part: a small loose part is too few
    // faces to tell candidates apart, as too small a sample would be.
    if (params.around >= 0 && sample.scored_vertices < kMinSearchVertices)
      throw InvalidArgument("vertex " + std::to_string(params.around) + " is on a connected part of " +
                            std::to_string(sample.scored_vertices) + " vertices: a search needs at least " +
                            std::to_string(kMinSearchVertices));
    // Confirming three took about as long as the sample's search (at 557K).
    const float split = params.confirm > 0 ? 0.5f : 1.f;
    const double tangential = tangential_for(sample.mesh);
    evaluate_all(sample.mesh, sample.scored, out.noise, out.ranking, tangential, params, cands,
                 detail::progress_slice(progress, 0.f, split));
    for (Candidate& c : cands) c.c.on_sample = true;
    std::vector<Candidate> best;
    for (std::size_t i = 0; i < cands.size() && best.size() < std::size_t(params.confirm); ++i)
      if (std::isfinite(cands[i].c.score)) best.push_back(cands[i]);
    if (!best.empty())
      evaluate_all(mesh, {}, out.noise, out.ranking, tangential, params, best,
                   detail::progress_slice(progress, split, 1.f), true);
    for (Candidate& c : best) c.c.on_sample = false;
    // One that ran on the sample but fails on the whole mesh is no choice:
    // out of the ranking (its sample rank too), among the failed.
    std::vector<Candidate> rest;
    for (Candidate& c : cands) {
      bool confirmed = false;
      for (const Candidate& b : best) confirmed = confirmed || b.c.settings == c.c.settings;
      if (!confirmed) rest.push_back(std::move(c));
    }
    std::erase_if(best, [&](const Candidate& c) {
      if (std::isfinite(c.c.score)) return false;
      out.failed.push_back(c.c.label);
      return true;
    });
    cands = std::move(best);
    for (Candidate& c : rest) cands.push_back(std::move(c));
    out.sample_vertices = sample.scored_vertices;
    out.sample_margin = sample.mesh.n_vertices() - sample.scored_vertices;
    out.around = params.around;
  }
  while (!cands.empty() && !std::isfinite(cands.back().c.score)) {
    out.failed.push_back(cands.back().c.label);
    cands.pop_back();
  }
  if (cands.empty()) throw InvalidMesh("no method could run on this mesh: " + out.failed.front());
  for (Candidate& c : cands) out.ranked.push_back(std::move(c.c));
  return out;
}

}  // namespace bmd
