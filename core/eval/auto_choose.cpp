// Choosing without a reference (auto_choose.h).
#include "core/auto_choose.h"

#include "core/errors.h"
#include "core/noise_level.h"
#include "core/reference_free.h"
#include "core/parallel.h"

#include <algorithm>
#include <atomic>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

namespace bmd {

namespace {

std::string label_of(const MethodSettings& s) {
  std::string l = s.name();
  const std::string o = options_string(s);
  for (std::size_t i = 0, start = 0; i <= o.size(); ++i)
    if (i == o.size() || o[i] == ',') {
      if (i > start) {
        l += ' ';  // appended, not "" + substr: GCC 12 warns falsely on that (-Wrestrict)
        l.append(o, start, i - start);
      }
      start = i + 1;
    }
  return l;
}

}  // namespace

AutoResult auto_choose(const Mesh& mesh, const AutoParams& params, const ProgressFn& progress) {
  if (params.max_iterations < 1) throw InvalidArgument("max_iterations must be >= 1");
  if (params.patience < 1) throw InvalidArgument("patience must be >= 1");
  AutoResult out;
  out.mean_edge = mean_edge_length(mesh);
  out.noise_sigma = params.noise_sigma > 0 ? params.noise_sigma : estimate_noise_level(mesh).sigma;
  if (!(out.noise_sigma > 0) || !(out.mean_edge > 0))
    throw InvalidMesh("the mesh shows no noise level to choose against (no patch could be fitted)");
  const ReferenceFreeEstimator estimator(mesh, out.noise_sigma);
  const double noise_edges = out.noise_sigma / out.mean_edge;

  std::vector<AutoCandidate> cands;
  std::vector<int> budgets;
  for (const MethodInfo& m : methods()) {
    if (!m.search_grid) continue;
    for (MethodSettings& s : m.search_grid(m, noise_edges)) {
      cands.push_back({std::move(s), 0, 0, {}});
      budgets.push_back(std::min(params.max_iterations, m.search_iterations));
    }
  }
  // One candidate per thread at a time: each result is its own, so the
  // ranking does not depend on the thread count.
  std::atomic<std::size_t> next{0}, done{0};
  std::atomic<bool> cancel{false};
  std::mutex error_mutex;
  std::exception_ptr error;
  auto work = [&](bool report) {
    for (;;) {
      const std::size_t i = next.fetch_add(1);
      if (i >= cands.size() || cancel) return;
      try {
        AutoCandidate& c = cands[i];
        Mesh m = mesh;
        auto stepper = c.settings.method()->make(m, c.settings, {});
        double best = estimator.evaluate(m).estimate;
        int best_it = 0;
        for (int it = 1; it <= budgets[i] && !cancel; ++it) {
          stepper->step(m, {}, it < budgets[i], 1);
          const double e = estimator.evaluate(m).estimate;
          if (e < best) best = e, best_it = it;
          if (it - best_it >= params.patience) break;
        }
        c.iterations = best_it;
        c.estimate = best;
        c.label = label_of(c.settings);
      } catch (const Cancelled&) {
        cancel = true;
      } catch (const Error& e) {
        // A method that cannot run on this mesh (a solver that cannot
        // factorise degenerate geometry) is left out, not the whole search.
        cands[i].estimate = std::numeric_limits<double>::infinity();
        cands[i].label = label_of(cands[i].settings) + " (failed: " + e.what() + ")";
      } catch (...) {
        std::lock_guard<std::mutex> lock(error_mutex);
        if (!error) error = std::current_exception();
        cancel = true;
      }
      const std::size_t d = done.fetch_add(1) + 1;
      if (report && progress && !progress(float(d) / float(cands.size()))) cancel = true;
    }
  };
  const int threads = std::max(1, std::min<int>(detail::resolve_threads(params.threads), int(cands.size())));
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(work, false);
  work(true);
  for (auto& t : pool) t.join();
  if (error) std::rethrow_exception(error);
  if (cancel) throw Cancelled();
  std::stable_sort(cands.begin(), cands.end(),
                   [](const AutoCandidate& a, const AutoCandidate& b) { return a.estimate < b.estimate; });
  while (!cands.empty() && !std::isfinite(cands.back().estimate)) {
    out.failed.push_back(cands.back().label);
    cands.pop_back();
  }
  if (cands.empty()) throw InvalidMesh("no method could run on this mesh: " + out.failed.front());
  out.ranked = std::move(cands);
  return out;
}

}  // namespace bmd
