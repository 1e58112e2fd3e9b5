// Long work (loading, filter steps, judging) on a worker thread. The worker
// owns its inputs (a mesh of its own), reports a progress fraction, and tells
// the frame loop what came of it through typed messages (JobMessage), which
// the frame loop takes and handles in one place (Viewer::poll_job). The one
// thing shared: once a step hands over its geometry, its mesh is the
// document's current mesh, which both threads then only read (the worker for
// the curvature) until the job is done.
#pragma once

#include "history_codec.h"
#include "judge.h"
#include "memory_use.h"
#include "method.h"
#include "render_arrays.h"
#include "pane_id.h"
#include "texture.h"

#include "core/eval/auto_choose.h"
#include "core/filter/bilateral.h"
#include "core/io/io.h"
#include "core/mesh.h"

#include <atomic>
#include <cstdint>
#include <filesystem>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <thread>
#include <variant>
#include <vector>

namespace bmd::viewer {

// Called on a job's thread when it has something for the frame loop, so the
// loop wakes now rather than at its next timeout. The window layer installs
// glfwPostEmptyEvent; without one (tests, which poll) nothing is called.
using JobWakeFn = void (*)();
void set_job_wake(JobWakeFn wake);

struct LoadResult {
  std::filesystem::path path;
  // The mesh as loaded: the document shares it between the mesh as loaded
  // and both panes until a pane changes its positions.
  std::shared_ptr<Mesh> mesh;
  std::shared_ptr<const MeshTopology> topology;  // built once here, reused by every step
  LoadReport report;
  FileAttributes attributes;  // what the file carries besides the mesh, for saving it back
  VertexArrays arrays;
  std::shared_ptr<const DrawTexture> texture;  // the file's texture, if it has coordinates (texture.h)
  std::vector<PhaseMemory> memory;  // resident memory each load phase added (--benchmark)
};

struct StepResult {
  // The stepped mesh (the job's `work`): the document makes it its current
  // mesh rather than copying the positions out of it and into another.
  std::shared_ptr<Mesh> mesh;
  std::uint64_t positions_hash = 0;  // of `mesh`, computed off the frame loop
  VertexArrays arrays;  // positions and normals (slot order); the curvature follows
  MethodStepStats stats;
  MethodParams params;  // as the step ran them (the panel may have changed since)
  // Where the job's time went, ms: the method's step, making the render
  // arrays (--benchmark prints them; the undo entry's packing follows).
  double step_ms = 0, arrays_ms = 0;
};

// What a job tells the frame loop: one type per outcome.
struct JobLoaded {  // Job::load
  LoadResult result;
};
struct JobStepGeometry {  // Job::step, first: the new shape, to show at once
  PaneId pane = PaneId::B;
  StepResult result;
};
struct JobStepUndo {  // Job::step, second: the undo entry of the shape just sent
  PaneId pane = PaneId::B;
  // The step's start packed against the stepped positions, as the undo entry
  // stores it (Document::apply_step_undo): packed after the new shape went
  // to the frame loop, which then shows it that much sooner (150 ms at 557K
  // vertices), and by the worker, so the frame loop does not pack either.
  // Its own message, so that a failure after it (the curvature, the
  // judgement) cannot lose it.
  PackedArray before_packed;
  double pack_ms = 0;
};
struct JobStepDone {  // Job::step, last: the curvature, and the judgement when asked
  PaneId pane = PaneId::B;
  std::vector<float> curvature;  // per slot
  std::optional<Judgement> judgement;
  int judged_iteration = 0;
};
struct JobReferenceLoaded {  // Job::reference
  std::filesystem::path path;
  std::shared_ptr<const Evaluator> evaluator;
  std::vector<std::string> notes;
};
struct JobJudged {  // Job::evaluate
  PaneId pane = PaneId::B;
  int iteration = 0;
  Judgement judgement;
};
struct JobSuggested {  // Job::suggest
  AutoResult result;
};
struct JobFailed {  // any job: the error text, and whether the user cancelled
  std::string error;
  bool cancelled = false;
};
using JobMessage =
    std::variant<JobLoaded, JobStepGeometry, JobStepUndo, JobStepDone, JobReferenceLoaded, JobJudged, JobSuggested, JobFailed>;

class Job {
 public:
  enum class Kind { Load, Step, Reference, Evaluate, Suggest };

  static std::unique_ptr<Job> load(const std::filesystem::path& path);
  // Steps `mesh` (the pane's own current mesh, Document::step_mesh) in
  // place: no second OpenMesh mesh (120 bytes per vertex), only a copy of
  // the start positions (24) for the undo entry, freed once it is packed.
  // A null `mesh` (the pane's first step) is first made as a copy of
  // `original` on the job's thread, so the window keeps drawing meanwhile.
  // The frame loop reads no positions of that pane until the step's
  // geometry is adopted (Document::stepping); a failed or cancelled step
  // puts the start positions back before it reports.
  // `pane`: the document pane the result goes to.
  static std::unique_ptr<Job> step(std::shared_ptr<Mesh> mesh, std::shared_ptr<const Mesh> original,
                                   std::shared_ptr<const MeshTopology> topology,
                                   std::shared_ptr<MethodStepper> stepper, const MethodParams& params,
                                   int target_iteration, PaneId pane = PaneId::B,
                                   std::shared_ptr<const JudgeContext> judge = nullptr, bool more_steps_follow = true);
  // Loads a reference mesh and builds its evaluator (BVH) against `current`
  // (for the notes: other connectivity, other units).
  static std::unique_ptr<Job> reference(const std::filesystem::path& path, std::shared_ptr<const Mesh> current);
  // Judges `mesh` (a pane's current mesh, which the frame loop leaves alone
  // while a job runs) at `iteration`.
  static std::unique_ptr<Job> evaluate(std::shared_ptr<const Mesh> mesh, std::shared_ptr<const JudgeContext> ctx,
                                       int iteration, PaneId pane);

  // Chooses a method, its parameters and iterations for `mesh` without a
  // reference (core/auto_choose.h), on the job's thread; cancellable.
  static std::unique_ptr<Job> suggest(std::shared_ptr<const Mesh> mesh, const AutoParams& params = {});

  Job(const Job&) = delete;
  Job& operator=(const Job&) = delete;
  ~Job();  // cancels and joins

  Kind kind() const { return kind_; }
  PaneId pane() const { return pane_; }
  const std::string& label() const { return label_; }
  float progress() const { return progress_.load(); }
  // What a load is doing now ("reading", "adjacency", ...): after the file is
  // read, a big mesh still needs seconds of preparation, reported as its own
  // part of the bar rather than a bar sitting at 100 %. Empty for steps.
  const char* phase() const { return phase_.load(); }
  bool done() const { return done_.load(); }
  void cancel() { cancel_ = true; }
  void join();

  // The messages posted since the last call, in order. A finished job's
  // last message is posted before done() turns true.
  std::vector<JobMessage> take_messages();

  // A step hands over its geometry first (positions, normals, stats: the
  // frame can show the new shape at once) and its curvature when done.
  bool geometry_ready() const { return geometry_ready_.load(std::memory_order_acquire); }

 private:
  Job(Kind k, std::string label) : kind_(k), label_(std::move(label)) {}
  ProgressFn progress_fn();
  void run(std::function<void()> body);  // starts the worker thread; an exception becomes a JobFailed
  void post(JobMessage m);
  // Progress of one phase mapped into [from, to] of the bar.
  ProgressFn phase_fn(const char* name, float from, float to);

  Kind kind_;
  std::string label_;
  PaneId pane_ = PaneId::B;
  std::atomic<float> progress_{0};
  std::atomic<const char*> phase_{""};  // string literals only
  std::atomic<bool> cancel_{false};
  std::atomic<bool> done_{false};
  std::atomic<bool> geometry_ready_{false};
  std::mutex messages_mutex_;
  std::vector<JobMessage> messages_;
  std::thread thread_;
};

}  // namespace bmd::viewer
