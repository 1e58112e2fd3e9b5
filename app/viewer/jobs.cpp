// The load and step workers: each owns its inputs and leaves a result for
// the frame loop to swap in.
#include "jobs.h"

#include "memory_use.h"

#include "heap_trim.h"

#include "core/errors.h"


#include <algorithm>
#include <chrono>
#include <cmath>
#include <exception>
#include <utility>

namespace bmd::viewer {
namespace {

// Set once by the window layer before any job starts; read by job threads.
std::atomic<JobWakeFn> job_wake{nullptr};

void wake_frame_loop() {
  if (JobWakeFn w = job_wake.load()) w();
}

}  // namespace

void set_job_wake(JobWakeFn wake) { job_wake = wake; }

// Every job's thread: the body (which posts its results), or a JobFailed
// (the error text, and whether it was a cancel), then a wake-up of the loop
// now rather than at its next timeout.
void Job::run(std::function<void()> body) {
  thread_ = std::thread([this, body = std::move(body)]() mutable {
    try {
      body();
    } catch (const Cancelled& e) {
      post(JobFailed{e.what(), true});
    } catch (const std::exception& e) {
      post(JobFailed{e.what(), false});
    }
    done_ = true;
    wake_frame_loop();
  });
}

void Job::post(JobMessage m) {
  std::lock_guard lock(messages_mutex_);
  messages_.push_back(std::move(m));
}

std::vector<JobMessage> Job::take_messages() {
  std::lock_guard lock(messages_mutex_);
  return std::exchange(messages_, {});
}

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
  j->run([j, path]() {
    LoadResult r;
    r.path = path;
    LoadOptions opt;
    opt.attributes = &r.attributes;
    MemoryLedger ledger;
    // Shares of the bar measured on a 557K-vertex binary PLY.
    opt.progress = j->phase_fn("reading", 0.f, 0.6f);
    // Not make_shared: OpenMesh's meshes have no move constructor, so it would
    // copy the loaded mesh (1.3 GB at 8.9M vertices, a third of the load);
    // `new` initialises the mesh from the returned value in place.
    r.mesh = std::shared_ptr<Mesh>(new Mesh(load_mesh(path, &r.report, opt)));
    if (r.mesh->n_faces() == 0) throw InvalidMesh(path.string() + ": the file has no faces to show");
    ledger.mark("mesh");
    auto check = [j] {
      if (j->cancel_) throw Cancelled();
    };
    j->phase_fn("adjacency", 0.6f, 0.75f);
    r.topology = std::make_shared<const MeshTopology>(build_topology(*r.mesh));
    ledger.mark("topology");
    check();
    // Neither the steps' own copy of the mesh nor the filter's neighbour
    // lists are made here: the first step makes them (document.h), so a
    // mesh that is only looked at never holds them and shows sooner.
    j->phase_fn("normals and curvature", 0.75f, 1.f);
    compute_arrays(*r.mesh, r.arrays, true, r.topology.get());
    ledger.mark("render_arrays");
    check();
    if (const SurfaceTexture t = surface_texture(*r.mesh, r.attributes, path); !t.empty() || !t.notes.empty())
      r.texture = std::make_shared<const DrawTexture>(draw_texture(t, *r.mesh, slots_of_vertices(*r.topology)));
    check();
    j->progress_ = 1.f;
    // The reading's temporaries (file bytes, soup, the build's corner
    // lists: about 200 bytes per vertex) go back to the OS; the viewer
    // never needs that much again.
    app::release_freed_memory();
    ledger.mark("freed");
    r.memory = ledger.phases();
    j->post(JobLoaded{std::move(r)});
  });
  return job;
}

std::unique_ptr<Job> Job::step(std::shared_ptr<Mesh> work, std::shared_ptr<const Mesh> original,
                               std::shared_ptr<const MeshTopology> topology, std::shared_ptr<MethodStepper> stepper,
                               const MethodParams& params, int target_iteration, PaneId pane,
                               std::shared_ptr<const JudgeContext> judge_ctx, bool more_steps_follow) {
  std::unique_ptr<Job> job(new Job(Kind::Step, std::string(pane == PaneId::A ? "A" : "B") + ": " +
                                                   method_cli_name(params) + " step to iteration " +
                                                   std::to_string(target_iteration)));
  job->pane_ = pane;
  Job* j = job.get();
  j->run([j, work = std::move(work), original = std::move(original), topo = std::move(topology),
          stepper = std::move(stepper), params, judge_ctx = std::move(judge_ctx), target_iteration,
          more_steps_follow]() mutable {
    StepResult r;
    if (!work) work = std::make_shared<Mesh>(*original);  // the pane's own copy, made here
    original.reset();
    const std::size_t n = work->n_vertices();
    auto& points = work->property(work->points_pph()).data_vector();
    std::vector<Vec3> start(points.begin(), points.end());
    const auto t0 = std::chrono::steady_clock::now();
    try {
      r.stats = stepper->step(*work, params, j->progress_fn(), more_steps_follow);
      // A lone step on a big mesh (no lists kept) gives its workspace back
      // before the undo entry and the arrays are made: about 56 bytes per
      // vertex at the step's peak, for one allocation more per step.
      if (!more_steps_follow) stepper->release_workspace();
    } catch (...) {
      std::copy(start.begin(), start.end(), points.begin());  // the pane keeps its shape
      throw;
    }
    const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
    r.params = params;
    // The new shape goes to the frame loop first; the undo entry is packed
    // while it is drawn (the start positions stay until then).
    const auto t1 = std::chrono::steady_clock::now();
    compute_arrays(*work, r.arrays, false, topo.get());
    r.step_ms = ms;
    r.arrays_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t1).count();
    r.mesh = work;
    r.positions_hash = positions_hash(*work);
    const double max_displacement = r.stats.max_displacement;
    j->post(JobStepGeometry{j->pane_, std::move(r)});
    j->geometry_ready_.store(true, std::memory_order_release);
    wake_frame_loop();  // show the new shape; the undo entry and the curvature follow
    {
      const auto t2 = std::chrono::steady_clock::now();
      JobStepUndo undo{j->pane_, pack_doubles({start.data()->data(), 3 * n}, {work->points()->data(), 3 * n}), 0};
      undo.pack_ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t2).count();
      std::vector<Vec3>().swap(start);
      j->post(std::move(undo));
    }
    JobStepDone done{j->pane_, {}, std::nullopt, 0};
    // On every thread, although the frame that shows the new shape is drawn
    // meanwhile: the next step of Play waits for this, and the step's work
    // comes before the frame's.
    done.curvature = slot_curvature(*work, *topo);
    // The judgement after the curvature: the shape is on screen already.
    if (judge_ctx && !j->cancel_) {
      done.judgement = judge(*work, *judge_ctx, target_iteration, max_displacement, ms);
      done.judged_iteration = target_iteration;
    }
    j->post(std::move(done));
  });
  return job;
}

std::unique_ptr<Job> Job::reference(const std::filesystem::path& path, std::shared_ptr<const Mesh> current) {
  std::unique_ptr<Job> job(new Job(Kind::Reference, "Loading reference " + path.filename().string()));
  Job* j = job.get();
  j->run([j, path, current = std::move(current)]() {
    JobReferenceLoaded out;
    LoadOptions opt;
    opt.progress = j->phase_fn("reading", 0.f, 0.7f);
    Mesh ref = load_mesh(path, nullptr, opt);
    j->phase_fn("BVH", 0.7f, 1.f);
    auto ev = std::make_shared<const Evaluator>(ref);
    if (!ev->same_connectivity(*current))
      out.notes.push_back("other connectivity (" + std::to_string(ref.n_vertices()) + " vertices, " +
                                   std::to_string(ref.n_faces()) + " faces against " +
                                   std::to_string(current->n_vertices()) + " and " +
                                   std::to_string(current->n_faces()) +
                                   "): surface distances only, as fractions of its bounding-box diagonal");
    if (std::string w = ev->units_warning(*current); !w.empty()) out.notes.push_back(w);
    out.path = path;
    out.evaluator = std::move(ev);
    j->post(std::move(out));
  });
  return job;
}

std::unique_ptr<Job> Job::suggest(std::shared_ptr<const Mesh> mesh, const AutoParams& params) {
  std::unique_ptr<Job> job(new Job(Kind::Suggest, "Suggesting a method"));
  Job* j = job.get();
  j->run([j, p = params, mesh = std::move(mesh)]() { j->post(JobSuggested{auto_choose(*mesh, p, j->progress_fn())}); });
  return job;
}

std::unique_ptr<Job> Job::evaluate(std::shared_ptr<const Mesh> mesh, std::shared_ptr<const JudgeContext> ctx,
                                   int iteration, PaneId pane) {
  std::unique_ptr<Job> job(new Job(Kind::Evaluate, std::string("Judging ") + (pane == PaneId::A ? "A" : "B") +
                                                       " at iteration " + std::to_string(iteration)));
  job->pane_ = pane;
  Job* j = job.get();
  j->run([j, pane, mesh = std::move(mesh), ctx = std::move(ctx), iteration]() {
    j->post(JobJudged{pane, iteration, judge(*mesh, *ctx, iteration, kNotComputed, kNotComputed)});
  });
  return job;
}

void Job::join() {
  if (thread_.joinable()) thread_.join();
}

Job::~Job() {
  cancel_ = true;
  join();
}

}  // namespace bmd::viewer
