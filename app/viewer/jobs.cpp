// The load and step workers: each owns its inputs and leaves a result for
// the frame loop to swap in.
#include "jobs.h"

#include "core/errors.h"

#include <GLFW/glfw3.h>  // glfwPostEmptyEvent (GLFW_INCLUDE_NONE is set by CMake)

#include <cmath>
#include <exception>

namespace bmd::viewer {

ProgressFn Job::progress_fn() {
  return [this](float f) {
    progress_ = f;
    return !cancel_.load();
  };
}

ProgressFn Job::phase_fn(const char* name, float from, float to) {
  phase_ = name;
  progress_ = from;
  return [this, from, to](float f) {
    progress_ = from + (to - from) * f;
    return !cancel_.load();
  };
}

std::unique_ptr<Job> Job::load(const std::filesystem::path& path) {
  std::unique_ptr<Job> job(new Job(Kind::Load, "Loading " + path.filename().string()));
  Job* j = job.get();
  j->thread_ = std::thread([j, path] {
    try {
      LoadResult r;
      r.path = path;
      LoadOptions opt;
      // Shares of the bar measured on a 557K-vertex binary PLY.
      opt.progress = j->phase_fn("reading", 0.f, 0.45f);
      r.mesh = load_mesh(path, &r.report, opt);
      if (r.mesh.n_faces() == 0) throw InvalidMesh(path.string() + ": the file has no faces to show");
      auto check = [j] {
        if (j->cancel_) throw Cancelled();
      };
      j->phase_fn("adjacency", 0.45f, 0.55f);
      r.triangles = triangle_indices(r.mesh);
      r.topology = std::make_shared<const MeshTopology>(build_topology(r.mesh));
      check();
      j->phase_fn("copy for the steps", 0.55f, 0.6f);
      r.work = std::make_shared<Mesh>(r.mesh);
      check();
      j->phase_fn("normals and curvature", 0.6f, 0.75f);
      compute_arrays(r.mesh, r.arrays, true, r.topology.get());
      check();
      r.workspace = std::make_shared<BilateralFilter>(r.topology);
      const BilateralParams lists;  // the core's defaults: rho = 2 mean edges, as the viewer's default
      const double edge = mean_edge_length(r.mesh);
      // The lists are only a shortcut, so a failure here (out of memory, a
      // radius that overflows) must not fail the load: the first step builds them.
      if (std::isfinite(edge) && edge > 0) {
        try {
          r.workspace->prepare(r.mesh, lists, j->phase_fn("neighbour lists", 0.75f, 1.f));
        } catch (const std::exception&) {
          if (j->cancel_) throw;
          r.workspace = std::make_shared<BilateralFilter>(r.topology);
        }
      }
      j->progress_ = 1.f;
      j->load_result = std::move(r);
    } catch (const Cancelled& e) {
      j->error = e.what();
      j->cancelled = true;
    } catch (const std::exception& e) {
      j->error = e.what();
    }
    j->done_ = true;
    glfwPostEmptyEvent();  // wake the frame loop now rather than at its next timeout
  });
  return job;
}

std::unique_ptr<Job> Job::step(std::shared_ptr<Mesh> work, std::vector<Vec3> start,
                               std::shared_ptr<const MeshTopology> topology, std::shared_ptr<MethodStepper> stepper,
                               const MethodParams& params, int target_iteration, Slot pane) {
  std::unique_ptr<Job> job(new Job(Kind::Step, std::string(pane == Slot::Before ? "A" : "B") + ": " +
                                                   method_cli_name(params.kind) + " step to iteration " +
                                                   std::to_string(target_iteration)));
  job->pane_ = pane;
  Job* j = job.get();
  j->thread_ = std::thread([j, work = std::move(work), start = std::move(start), topo = std::move(topology),
                            stepper = std::move(stepper), params]() mutable {
    try {
      StepResult r;
      set_positions(*work, start);
      r.stats = stepper->step(*work, params, j->progress_fn());
      r.params = params;
      compute_arrays(*work, r.arrays, false, topo.get());
      r.mesh = work;
      r.positions_hash = positions_hash(*work);
      r.before = std::move(start);
      j->step_geometry = std::move(r);
      j->geometry_ready_.store(true, std::memory_order_release);
      glfwPostEmptyEvent();  // show the new shape, then compute the curvature
      {
        std::unique_lock lock(j->drawn_mutex_);
        j->drawn_cv_.wait_for(lock, std::chrono::milliseconds(500), [j] { return j->drawn_; });
      }
      j->step_curvature = slot_curvature(*work, *topo);
    } catch (const Cancelled& e) {
      j->error = e.what();
      j->cancelled = true;
    } catch (const std::exception& e) {
      j->error = e.what();
    }
    j->done_ = true;
    glfwPostEmptyEvent();  // wake the frame loop now rather than at its next timeout
  });
  return job;
}

void Job::join() {
  if (thread_.joinable()) thread_.join();
}

void Job::geometry_drawn() {
  {
    std::lock_guard lock(drawn_mutex_);
    drawn_ = true;
  }
  drawn_cv_.notify_one();
}

Job::~Job() {
  cancel_ = true;
  geometry_drawn();  // a worker waiting for the frame must not hold up the join
  join();
}

}  // namespace bmd::viewer
