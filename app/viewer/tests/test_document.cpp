// Unit tests of the viewer's document (meshes, history, parameters, pick)
// without a window: the load and step jobs run as in the viewer, on their
// worker threads, and the test plays the frame loop's part.
#include "command_line.h"
#include "document.h"
#include "jobs.h"
#include "overlay.h"

#include "core/errors.h"
#include "core/filter/estimate.h"
#include "core/volume.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <filesystem>
#include <thread>

using namespace bmd;
using namespace bmd::viewer;

namespace {

// The active pane's mesh (never lent to a step in these tests when read).
const Mesh& current(const Document& doc) { return *doc.mesh(doc.active()); }

void wait_for(const std::function<bool()>& ready) {
  while (!ready()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
}

// The one message of type T among `messages` (a failure is reported).
template <class T>
T take(std::vector<JobMessage>&& messages) {
  for (JobMessage& m : messages) {
    if (auto* t = std::get_if<T>(&m)) return std::move(*t);
    if (auto* f = std::get_if<JobFailed>(&m)) ADD_FAILURE() << "job failed: " << f->error;
  }
  ADD_FAILURE() << "no such message";
  return T{};
}

// A document holding the bundled noisy fandisk (6,475 vertices), or `path`.
Document loaded(const std::filesystem::path& path = BMD_TEST_MESH) {
  auto job = Job::load(path);
  wait_for([&] { return job->done(); });
  job->join();
  Document doc;
  doc.adopt(take<JobLoaded>(job->take_messages()).result);
  return doc;
}

// One filter step the way the frame loop runs it: geometry first, then the
// curvature once the new shape is "drawn".
void step(Document& doc) {
  std::string why;
  ASSERT_TRUE(doc.can_step(why)) << why;
  const PaneId pane = doc.active();
  const MethodParams params = doc.step_params();  // before the mesh is lent, as start_step does
  auto job = Job::step(doc.step_mesh(), doc.shared_original(), doc.shared_topology(), doc.stepper(), params,
                       doc.iteration() + 1, pane);
  // The geometry comes first and the curvature after it, as the frame loop
  // takes them (both may be in by the time it looks).
  wait_for([&] { return job->done(); });
  job->join();
  ASSERT_TRUE(job->geometry_ready());
  std::vector<JobMessage> messages = job->take_messages();
  ASSERT_EQ(messages.size(), 3u);
  ASSERT_TRUE(std::holds_alternative<JobStepGeometry>(messages[0]));
  doc.apply_step_geometry(pane, std::move(std::get<JobStepGeometry>(messages[0]).result));
  ASSERT_TRUE(std::holds_alternative<JobStepUndo>(messages[1]));
  doc.apply_step_undo(pane, std::move(std::get<JobStepUndo>(messages[1]).before_packed));
  ASSERT_TRUE(std::holds_alternative<JobStepDone>(messages[2]));
  doc.apply_step_curvature(pane, std::move(std::get<JobStepDone>(messages[2]).curvature));
}

}  // namespace

TEST(Document, LoadGivesDefaultsAndNoHistory) {
  Document doc = loaded();
  ASSERT_TRUE(doc.has_mesh());
  EXPECT_EQ(current(doc).n_vertices(), 6475u);
  EXPECT_EQ(doc.iteration(), 0);
  EXPECT_EQ(doc.undo_depth(), 0u);
  EXPECT_EQ(doc.redo_depth(), 0u);
  EXPECT_FALSE(doc.unsaved());
  EXPECT_TRUE(doc.take_changes().mesh);
  EXPECT_FALSE(doc.take_changes().any());  // taken once
  EXPECT_DOUBLE_EQ(doc.params().sigma_c, doc.mean_edge());
  EXPECT_DOUBLE_EQ(doc.params().rho, 2 * doc.mean_edge());
  // The core's one default rule, as bmd denoise applies it.
  EXPECT_DOUBLE_EQ(doc.params().sigma_s, kDefaultSigmaSEdges * doc.mean_edge());
  EXPECT_EQ(doc.before().positions, doc.after().positions);
  EXPECT_EQ(doc.after().curvature.size(), 6475u);
}

TEST(Document, UndoRestoresExactPositionsAndRedoReturns) {
  Document doc = loaded();
  std::vector<std::vector<Vec3>> states{positions(current(doc))};
  std::vector<std::vector<float>> curvatures{doc.after().curvature};
  for (int i = 0; i < 3; ++i) {
    step(doc);
    states.push_back(positions(current(doc)));
    curvatures.push_back(doc.after().curvature);
  }
  EXPECT_EQ(doc.iteration(), 3);
  EXPECT_EQ(doc.undo_depth(), 3u);
  EXPECT_NE(states[3], states[0]);
  doc.take_changes();

  ASSERT_TRUE(doc.undo());
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.iteration(), 1);
  EXPECT_EQ(positions(current(doc)), states[1]);  // bit for bit
  EXPECT_EQ(doc.after().curvature, curvatures[1]);
  EXPECT_EQ(doc.positions_hash(), positions_hash(current(doc)));
  DocumentChanges c = doc.take_changes();
  EXPECT_TRUE(c.geometry[1] && c.curvature[1] && !c.mesh);

  ASSERT_TRUE(doc.redo());
  EXPECT_EQ(doc.iteration(), 2);
  EXPECT_EQ(positions(current(doc)), states[2]);
  EXPECT_EQ(doc.redo_depth(), 1u);

  // A new step from here drops what could be redone.
  step(doc);
  EXPECT_EQ(doc.redo_depth(), 0u);
  EXPECT_FALSE(doc.redo());
  EXPECT_EQ(positions(current(doc)), states[3]);  // the filter is deterministic

  while (doc.undo()) {
  }
  EXPECT_EQ(doc.iteration(), 0);
  EXPECT_EQ(positions(current(doc)), states[0]);
}

TEST(Document, ResetIsUndoable) {
  Document doc = loaded();
  EXPECT_FALSE(doc.reset());  // already as loaded
  step(doc);
  step(doc);
  const auto stepped = positions(current(doc));
  ASSERT_TRUE(doc.reset());
  EXPECT_EQ(doc.iteration(), 0);
  EXPECT_EQ(positions(current(doc)), positions(doc.original()));
  EXPECT_EQ(doc.after().positions, doc.before().positions);
  EXPECT_EQ(doc.after().curvature, doc.before().curvature);
  EXPECT_FALSE(doc.reset());
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.iteration(), 2);
  EXPECT_EQ(positions(current(doc)), stepped);
}

TEST(Document, HistoryBudgetDropsTheOldestEntries) {
  Document doc = loaded();
  doc.set_budget({2, std::size_t(1) << 30});
  for (int i = 0; i < 4; ++i) step(doc);
  EXPECT_EQ(doc.undo_depth(), 2u);
  EXPECT_TRUE(doc.undo());
  EXPECT_TRUE(doc.undo());
  EXPECT_EQ(doc.iteration(), 2);  // iterations 0 and 1 were dropped
  EXPECT_FALSE(doc.undo());

  // A byte budget smaller than one entry keeps none: the budget holds at
  // any size, and the pane counts what it dropped (the panel shows it).
  Document small = loaded();
  small.set_budget({64, 1});
  step(small);
  step(small);
  step(small);
  EXPECT_EQ(small.undo_depth(), 0u);
  EXPECT_EQ(small.history_bytes(), 0u);
  EXPECT_EQ(small.history_dropped(), 3u);
  EXPECT_FALSE(small.undo());
  EXPECT_EQ(small.iteration(), 3);
}

// The best state by the stop rules' score stays reachable after the undo
// budget has dropped it, bit for bit, and going there is undoable.
TEST(Document, PinnedBestOutlivesTheUndoBudget) {
  Document doc = loaded();
  doc.set_budget({2, std::size_t(1) << 30});
  const double scores[] = {5.0, 3.0, 1.0, 2.0, 4.0, 6.0};  // iteration 2 is best
  std::vector<Vec3> best;
  for (int it = 0; it < 6; ++it) {
    if (it > 0) step(doc);
    Judgement j;
    j.record.iteration = it;
    j.record.estimate = scores[it];
    doc.set_judgement(PaneId::B, it, doc.positions_hash(), std::move(j));
    if (it == 2) best = positions(current(doc));
  }
  ASSERT_TRUE(doc.pinned(PaneId::B));
  EXPECT_EQ(doc.pinned(PaneId::B)->state.iteration, 2);
  EXPECT_DOUBLE_EQ(doc.pinned(PaneId::B)->score, 1.0);
  EXPECT_FALSE(doc.pinned(PaneId::B)->by_theta);
  EXPECT_EQ(doc.undo_depth(), 2u);  // iterations 3 and 4: 2 is out of the undo history
  const std::vector<Vec3> last = positions(current(doc));
  ASSERT_TRUE(doc.restore_pinned());
  EXPECT_EQ(doc.iteration(), 2);
  EXPECT_EQ(positions(current(doc)), best);
  EXPECT_EQ(doc.steps().size(), 2u);
  EXPECT_FALSE(doc.restore_pinned());  // already there
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.iteration(), 5);
  EXPECT_EQ(positions(current(doc)), last);

  // A score by theta (a reference came) outranks any estimate.
  Judgement t;
  t.record.iteration = 5;
  t.record.theta_deg = 9.0;
  t.record.estimate = 100.0;
  doc.set_judgement(PaneId::B, 5, doc.positions_hash(), std::move(t));
  EXPECT_TRUE(doc.pinned(PaneId::B)->by_theta);
  EXPECT_EQ(doc.pinned(PaneId::B)->state.iteration, 5);
  doc.clear_judgements();
  EXPECT_FALSE(doc.pinned(PaneId::B));
}

// Every state along steps, undo, redo and reset comes back bit for bit from
// the packed history (XOR deltas against the neighbouring state).
TEST(Document, PackedHistoryRestoresEveryStateBitForBit) {
  Document doc = loaded();
  std::vector<std::uint64_t> hashes{positions_hash(current(doc))};
  std::vector<std::vector<Vec3>> states{positions(current(doc))};
  std::vector<std::vector<float>> curvatures{doc.after().curvature};
  for (int i = 0; i < 4; ++i) {
    step(doc);
    states.push_back(positions(current(doc)));
    curvatures.push_back(doc.after().curvature);
  }
  for (int i = 3; i >= 0; --i) {
    ASSERT_TRUE(doc.undo());
    ASSERT_EQ(doc.iteration(), i);
    EXPECT_EQ(positions(current(doc)), states[std::size_t(i)]) << "undo to " << i;
    EXPECT_EQ(doc.after().curvature, curvatures[std::size_t(i)]) << "undo to " << i;
  }
  EXPECT_EQ(positions_hash(current(doc)), hashes[0]);
  for (int i = 1; i <= 4; ++i) {
    ASSERT_TRUE(doc.redo());
    EXPECT_EQ(positions(current(doc)), states[std::size_t(i)]) << "redo to " << i;
    EXPECT_EQ(doc.after().curvature, curvatures[std::size_t(i)]) << "redo to " << i;
  }
  // Reset and back, then undo across the reset's entry.
  ASSERT_TRUE(doc.reset());
  EXPECT_EQ(positions(current(doc)), states[0]);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(positions(current(doc)), states[4]);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(positions(current(doc)), states[3]);
  // The history is packed: smaller than the doubles and floats it restores.
  EXPECT_LT(doc.history_bytes(), 4 * 6475 * (sizeof(Vec3) + sizeof(float)));
  EXPECT_GT(doc.history_bytes(), 0u);
}

// With a byte budget of about two entries, the oldest go and the newest
// still restore exactly.
TEST(Document, HistoryByteBudgetDropsTheOldestAndStaysWithin) {
  Document probe = loaded();
  step(probe);
  const std::size_t one = probe.history_bytes();
  ASSERT_GT(one, 0u);

  Document doc = loaded();
  doc.set_budget({64, 2 * one + one / 2});
  std::vector<std::vector<Vec3>> states{positions(current(doc))};
  for (int i = 0; i < 5; ++i) {
    step(doc);
    states.push_back(positions(current(doc)));
    EXPECT_LE(doc.history_bytes(), doc.budget().max_bytes) << "after step " << i + 1;
  }
  EXPECT_GE(doc.undo_depth(), 1u);
  EXPECT_LE(doc.undo_depth(), 2u);
  EXPECT_EQ(doc.history_dropped(), 5u - doc.undo_depth());
  const std::size_t depth = doc.undo_depth();
  for (std::size_t k = 1; k <= depth; ++k) {
    ASSERT_TRUE(doc.undo());
    EXPECT_EQ(positions(current(doc)), states[5 - k]);
    EXPECT_LE(doc.history_bytes(), doc.budget().max_bytes);
  }
  EXPECT_FALSE(doc.undo());
  EXPECT_EQ(doc.iteration(), int(5 - depth));
}

// The mesh as loaded is one mesh shared by both panes until one changes.
TEST(Document, PanesShareTheLoadedMeshUntilTheyChange) {
  Document doc = loaded();
  EXPECT_TRUE(doc.shares_original(PaneId::A));
  EXPECT_TRUE(doc.shares_original(PaneId::B));
  EXPECT_EQ(doc.mesh(PaneId::A), &doc.original());
  const std::uint64_t loaded_hash = positions_hash(doc.original());
  step(doc);  // B
  EXPECT_FALSE(doc.shares_original(PaneId::B));
  EXPECT_TRUE(doc.shares_original(PaneId::A));
  EXPECT_EQ(positions_hash(doc.original()), loaded_hash);  // never written
  EXPECT_NE(positions_hash(current(doc)), loaded_hash);
  step(doc);
  ASSERT_TRUE(doc.undo());
  ASSERT_TRUE(doc.undo());  // back to the loaded shape, in a mesh of B's own
  EXPECT_EQ(positions_hash(current(doc)), loaded_hash);
  EXPECT_EQ(positions_hash(doc.original()), loaded_hash);
  ASSERT_TRUE(doc.redo());
  ASSERT_TRUE(doc.reset());
  EXPECT_TRUE(doc.shares_original(PaneId::B));
  EXPECT_EQ(positions_hash(doc.original()), loaded_hash);
  std::size_t held = 0;
  for (const BufferBytes& b : doc.buffers())
    if (b.name == "pane_a_mesh") held = b.bytes;
  EXPECT_EQ(held, 0u);  // A holds no mesh of its own
}

// A step writes the pane's own mesh in place: after any number of steps the
// document holds two meshes (as loaded, and B's), and a step that is
// cancelled halfway leaves B's shape as it was.
TEST(Document, AStepsUndoEntryArrivesAfterItsGeometry) {
  // The job packs the undo entry after it has sent the new shape: until
  // that entry is in, undo, redo and reset do nothing; then undo restores
  // the start exactly. A job that fails between the two leaves no entry that
  // cannot be restored: the pane's undo history is cleared.
  Document doc = loaded();
  step(doc);
  step(doc);
  const std::uint64_t start = positions_hash(current(doc));
  const int start_iteration = doc.iteration();
  auto run = [&] {
    auto job = Job::step(doc.step_mesh(), doc.shared_original(), doc.shared_topology(), doc.stepper(),
                         doc.method(), doc.iteration() + 1, PaneId::B);
    wait_for([&] { return job->done(); });
    job->join();
    std::vector<JobMessage> m = job->take_messages();
    EXPECT_EQ(m.size(), 3u);
    doc.apply_step_geometry(PaneId::B, std::move(std::get<JobStepGeometry>(m[0]).result));
    return m;
  };
  std::vector<JobMessage> messages = run();
  EXPECT_EQ(doc.iteration(), start_iteration + 1);
  EXPECT_TRUE(doc.pending_undo(PaneId::B));
  EXPECT_FALSE(doc.undo());
  EXPECT_FALSE(doc.reset());
  JobStepUndo& undo = std::get<JobStepUndo>(messages[1]);
  EXPECT_GT(undo.before_packed.words, 0u);
  doc.apply_step_undo(PaneId::B, std::move(undo.before_packed));
  doc.apply_step_curvature(PaneId::B, std::move(std::get<JobStepDone>(messages[2]).curvature));
  EXPECT_FALSE(doc.pending_undo(PaneId::B));
  EXPECT_FALSE(doc.drop_pending_undo(PaneId::B));
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.iteration(), start_iteration);
  EXPECT_EQ(positions_hash(current(doc)), start);
  ASSERT_TRUE(doc.redo());

  // The entry never in: end_step leaves it to the messages still to come,
  // then drop_pending_undo clears the history, which could restore nothing.
  ASSERT_GT(doc.undo_depth(), 1u);
  messages = run();
  doc.end_step(PaneId::B);
  EXPECT_TRUE(doc.pending_undo(PaneId::B));
  EXPECT_TRUE(doc.drop_pending_undo(PaneId::B));
  EXPECT_EQ(doc.undo_depth(), 0u);
  EXPECT_FALSE(doc.undo());
  EXPECT_EQ(doc.iteration(), start_iteration + 2);
}

TEST(Document, StepsWriteOneMeshInPlaceAndACancelPutsItBack) {
  Document doc = loaded();
  auto mesh_bytes_held = [&] {
    std::size_t sum = 0;
    for (const BufferBytes& b : doc.buffers())
      if (b.name.find("mesh") != std::string::npos) sum += b.bytes;
    return sum;
  };
  // The first step gets no mesh to write: its job copies the mesh as loaded
  // (off the frame loop), and the pane shows the shared one meanwhile.
  EXPECT_EQ(doc.step_mesh(), nullptr);
  EXPECT_TRUE(doc.shares_original(PaneId::B));
  doc.end_step(PaneId::B);
  step(doc);
  EXPECT_FALSE(doc.shares_original(PaneId::B));
  const Mesh* own = &current(doc);
  const std::size_t two_meshes = mesh_bytes_held();
  EXPECT_EQ(two_meshes, 2 * mesh_bytes(doc.original()));
  step(doc);
  step(doc);
  EXPECT_EQ(&current(doc), own);  // the same mesh, stepped in place
  EXPECT_EQ(mesh_bytes_held(), two_meshes);
  EXPECT_FALSE(doc.stepping(PaneId::B));

  const std::uint64_t before = positions_hash(current(doc));
  auto job = Job::step(doc.step_mesh(), doc.shared_original(), doc.shared_topology(), doc.stepper(), doc.method(),
                       doc.iteration() + 1, PaneId::B);
  EXPECT_TRUE(doc.stepping(PaneId::B));
  EXPECT_FALSE(doc.stepping(PaneId::A));
  // The pane's mesh is out with the job: nothing reaches it, and what would
  // write it does nothing.
  EXPECT_EQ(doc.mesh(PaneId::B), nullptr);
  EXPECT_EQ(doc.shared_mesh(PaneId::B), nullptr);
  EXPECT_NE(doc.mesh(PaneId::A), nullptr);
  EXPECT_FALSE(doc.undo());
  EXPECT_FALSE(doc.reset());
  EXPECT_THROW(doc.step_mesh(), InvalidArgument);
  // Nothing reads the positions the step writes: no save, no estimate there.
  const auto out = std::filesystem::temp_directory_path() / "bmd_test_document_stepping.ply";
  std::filesystem::remove(out);
  try {
    doc.save(out, true);
    ADD_FAILURE() << "saved a pane while a step writes it";
  } catch (const InvalidArgument& e) {
    EXPECT_EQ(std::string(e.what()),
              out.string() + ": not saved: a step is moving this pane's vertices; save once it is done");
  }
  EXPECT_FALSE(std::filesystem::exists(out));
  EXPECT_THROW(doc.estimate_on_face(PaneId::B, 0, Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3), doc.mean_edge()),
               InvalidArgument);
  EXPECT_NO_THROW(doc.estimate_on_face(PaneId::A, 0, Vec3(1.0 / 3, 1.0 / 3, 1.0 / 3), 3 * doc.mean_edge()));
  job->cancel();
  wait_for([&] { return job->done(); });
  job->join();
  doc.end_step(PaneId::B);
  EXPECT_FALSE(doc.stepping(PaneId::B));
  EXPECT_EQ(doc.mesh(PaneId::B), own);  // handed back
  const std::vector<JobMessage> messages = job->take_messages();
  const bool cancelled = !messages.empty() && std::holds_alternative<JobFailed>(messages.back()) &&
                         std::get<JobFailed>(messages.back()).cancelled;
  if (!cancelled) GTEST_SKIP() << "the step finished before it saw the cancel";
  EXPECT_FALSE(job->geometry_ready());
  EXPECT_EQ(positions_hash(current(doc)), before);
  EXPECT_EQ(doc.pane().positions_hash, before);
  EXPECT_EQ(doc.iteration(), 3);
}

TEST(Document, PanesShareTheLoadedRenderArraysUntilTheyChange) {
  Document doc = loaded();
  auto buffer = [&](const std::string& name) {
    for (const BufferBytes& b : doc.buffers())
      if (b.name == name) return b.bytes;
    ADD_FAILURE() << "no buffer " << name;
    return std::size_t(0);
  };
  // One set of arrays for A, B and Reset, counted once.
  EXPECT_EQ(doc.shared_arrays(PaneId::A), doc.shared_arrays(PaneId::B));
  EXPECT_GT(buffer("loaded_render_arrays"), 0u);
  EXPECT_EQ(buffer("pane_a_render_arrays"), 0u);
  EXPECT_EQ(buffer("pane_b_render_arrays"), 0u);
  const std::vector<float> loaded_positions = doc.before().positions;
  step(doc);  // B gets arrays of its own; A and the loaded ones are untouched
  EXPECT_NE(doc.shared_arrays(PaneId::A), doc.shared_arrays(PaneId::B));
  EXPECT_GT(buffer("pane_b_render_arrays"), 0u);
  EXPECT_EQ(buffer("pane_a_render_arrays"), 0u);
  EXPECT_EQ(doc.before().positions, loaded_positions);
  EXPECT_NE(doc.after().positions, loaded_positions);
  EXPECT_GT(buffer("pane_b_filter_workspace"), 0u);
  ASSERT_TRUE(doc.reset());  // shared again
  EXPECT_EQ(doc.shared_arrays(PaneId::A), doc.shared_arrays(PaneId::B));
  EXPECT_EQ(buffer("pane_b_render_arrays"), 0u);
  EXPECT_EQ(doc.after().positions, loaded_positions);
}

TEST(Document, UnsavedFollowsThePositionsNotTheIteration) {
  Document doc = loaded();
  EXPECT_FALSE(doc.unsaved());
  step(doc);
  EXPECT_TRUE(doc.unsaved());
  auto path = std::filesystem::temp_directory_path() / "bmd-document-test.obj";
  std::filesystem::remove(path);
  doc.save(path, false);
  EXPECT_FALSE(doc.unsaved());
  EXPECT_THROW(doc.save(path, false), Error);  // never overwrites unless asked
  doc.save(path, true);
  ASSERT_TRUE(doc.undo());
  EXPECT_TRUE(doc.unsaved());  // back to the loaded shape, which is not what was saved
  ASSERT_TRUE(doc.redo());
  EXPECT_FALSE(doc.unsaved());  // exactly what was saved
  std::filesystem::remove(path);
}

TEST(Document, SaveWritesBackWhatTheFileCarries) {
  const auto dir = std::filesystem::temp_directory_path() / "bmd-document-attributes";
  std::filesystem::create_directories(dir);
  // Two quads with UVs, a group and a material: a step moves the vertices,
  // the save keeps every other line.
  const std::string body = "mtllib m.mtl\nvt 0 0\nvt 1 0\nvt 1 1\nvt 0 1\ng part\nusemtl red\n"
                           "f 1/1 2/2 5/3 4/4\nf 2/1 3/2 6/3 5/4\n";
  {
    std::ofstream f(dir / "in.obj");
    f << "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0.3\nv 2 1 0\n" << body;
  }
  Document doc = loaded(dir / "in.obj");
  EXPECT_EQ(doc.attributes().arity, (std::vector<std::uint32_t>{4, 4}));
  EXPECT_EQ(doc.save_loss(dir / "out.off"),
            "OFF output does not carry materials, texture coordinates, groups over from the OBJ file: 3 attributes not "
            "written");
  EXPECT_EQ(doc.save_loss(dir / "out.obj"), "");
  step(doc);
  std::filesystem::remove(dir / "out.obj");
  EXPECT_TRUE(doc.save(dir / "out.obj", false).empty());
  std::ifstream in(dir / "out.obj");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("\n" + body), std::string::npos) << text;
  EXPECT_EQ(doc.save(dir / "out.off", true),
            std::vector<std::string>{"OFF output does not carry materials, texture coordinates, groups over from the "
                                     "OBJ file: 3 attributes not written"});
  std::filesystem::remove_all(dir);
}

TEST(Document, StepsKeptToTheRegionLeaveTheRestBitIdentical) {
  Document doc = loaded();
  const Mesh& o = doc.original();
  const Vec3 c = o.point(Mesh::VertexHandle(2220));
  doc.paint_selection(PaneId::B, c, 4 * doc.mean_edge(), true);
  const std::size_t n = doc.selected_count();
  ASSERT_GT(n, 20u);
  doc.grow_selection();
  const std::size_t grown = doc.selected_count();
  EXPECT_GT(grown, n);
  doc.shrink_selection();
  EXPECT_LT(doc.selected_count(), grown);
  doc.paint_selection(PaneId::B, c, 4 * doc.mean_edge(), false);  // Ctrl: removed again
  EXPECT_LT(doc.selected_count(), n);
  doc.clear_selection();
  doc.paint_selection(PaneId::B, c, 4 * doc.mean_edge(), true);
  EXPECT_EQ(doc.selected_count(), n);
  doc.region_settings().enabled = true;
  const MethodParams first = doc.step_params();
  ASSERT_TRUE(first.region);
  EXPECT_TRUE(first.region->options.empty());  // not saved yet: Copy as command cannot name it
  step(doc);
  // A continuing step shares the weights (one command of the chain).
  EXPECT_EQ(doc.step_params().region, doc.steps().back().region);
  step(doc);
  std::size_t moved = 0;
  for (auto v : o.vertices()) {
    const float w = doc.steps().back().region->weights[std::size_t(v.idx())];
    if (w == 0.f) {
      EXPECT_EQ(current(doc).point(v), o.point(v)) << v.idx();
    }
    moved += w == 1.f && current(doc).point(v) != o.point(v);
  }
  EXPECT_GT(moved, n / 2);
  // Without a reference: the estimate in the region (filtered) is below the
  // rest's (barely touched, near the noise level); kept until something changes.
  const ReferenceFreeEstimator est(o, 0.3 * doc.mean_edge());
  const auto [in, out] = doc.region_estimate(PaneId::B, &est);
  EXPECT_LT(in, out);
  EXPECT_GT(out, 0.9 * est.sigma());
  EXPECT_EQ(doc.region_estimate(PaneId::B, &est).first, in);
  EXPECT_TRUE(std::isnan(doc.region_estimate(PaneId::B, nullptr).first));
  // Saved, the command names the file; a new choice of border, new weights.
  const auto dir = std::filesystem::temp_directory_path() / "bmd-document-region";
  std::filesystem::create_directories(dir);
  doc.save_region(dir / "r.region", true);
  const MethodParams named = doc.step_params();
  EXPECT_NE(named.region->options.find("--region "), std::string::npos) << named.region->options;
  doc.region_settings().border_edges = 0;
  EXPECT_NE(doc.step_params().region->weights, named.region->weights);
  doc.clear_selection();
  EXPECT_THROW(doc.step_params(), InvalidArgument);  // enabled with nothing selected
  doc.load_region(dir / "r.region");
  EXPECT_EQ(doc.selected_count(), n);
  std::filesystem::remove_all(dir);
}

// The Judge tab's θ in the region and outside it, from the per-face errors.
TEST(Document, RegionThetaSplitsTheJudgedFaces) {
  Document doc = loaded();
  const auto nan2 = doc.region_theta(PaneId::B);
  EXPECT_TRUE(std::isnan(nan2.first) && std::isnan(nan2.second));  // not judged
  doc.paint_selection(PaneId::B, doc.original().point(Mesh::VertexHandle(2220)), 4 * doc.mean_edge(), true);
  Judgement j;
  j.record.iteration = 0;
  j.face_error_deg.assign(doc.original().n_faces(), 10.f);
  for (auto f : doc.original().faces()) {
    bool all = true;
    for (auto v : doc.original().fv_range(f)) all = all && doc.selection()[std::size_t(v.idx())];
    if (all) j.face_error_deg[std::size_t(f.idx())] = 2.f;
  }
  j.face_error_deg[0] = NAN;  // a collapsed face (outside): 90 degrees
  doc.set_judgement(PaneId::B, 0, doc.positions_hash(), std::move(j));
  const auto [in, out] = doc.region_theta(PaneId::B);
  EXPECT_DOUBLE_EQ(in, 2.0);
  EXPECT_GT(out, 10.0);
  EXPECT_LT(out, 10.1);
}

// A pick too small to reach a vertex is offered the smallest radius that
// reaches 8, and that radius gives an estimate.
TEST(Document, SmallestPickRadiusReachesEightVertices) {
  Document doc = loaded();
  const Mesh& m = doc.original();
  const auto f = Mesh::FaceHandle(100);
  Vec3 c(0, 0, 0);
  for (auto v : m.fv_range(f)) c += m.point(v) / 3.0;  // a face's centroid: no vertex there
  const double r8 = doc.smallest_pick_radius(PaneId::B, c);
  ASSERT_GT(r8, 0);
  std::size_t inside = 0, just_inside = 0;
  for (auto v : m.vertices()) {
    const double d = (m.point(v) - c).norm();
    inside += d < r8;
    just_inside += d < r8 * (1 - 1e-9);
  }
  EXPECT_EQ(inside, 8u);
  EXPECT_EQ(just_inside, 7u);  // the smallest such radius
  const EstimatedParams est = doc.estimate_on_face(PaneId::B, f.idx(), Vec3(1, 1, 1) / 3.0, r8);
  EXPECT_GT(est.sigma_s, 0);
  EXPECT_EQ(doc.smallest_pick_radius(PaneId::B, c, m.n_vertices() + 1), 0);
}

TEST(Document, PickSetsTheParameters) {
  Document doc = loaded();
  const double r = 0.1758;
  EstimatedParams est = doc.pick_vertex(2220, r);
  EXPECT_DOUBLE_EQ(doc.params().sigma_c, r);
  EXPECT_DOUBLE_EQ(doc.params().rho, 2 * r);
  EXPECT_DOUBLE_EQ(doc.params().sigma_s, estimate_parameters(current(doc), 2220, r).sigma_s);
  EXPECT_EQ(est.nearest_vertex, 2220);
  EXPECT_GT(est.neighbours, 1u);

  // Failures leave the parameters as they were.
  const BilateralParams before = doc.params();
  EXPECT_THROW(doc.pick_vertex(6475, r), InvalidArgument);
  EXPECT_EQ(doc.apply_pick(0, &est), PickOutcome::NoRadius);
  EXPECT_EQ(doc.apply_pick(r, nullptr), PickOutcome::NoRadius);
  EstimatedParams flat = est;
  flat.sigma_s = 0;
  EXPECT_EQ(doc.apply_pick(r, &flat), PickOutcome::NoSigmaS);
  EXPECT_DOUBLE_EQ(doc.params().sigma_c, before.sigma_c);
  EXPECT_DOUBLE_EQ(doc.params().sigma_s, before.sigma_s);
  EXPECT_DOUBLE_EQ(doc.params().rho, before.rho);

  // A pick on the "before" side reads the mesh as loaded, whatever the steps did.
  step(doc);
  const Vec3 b(1.0 / 3, 1.0 / 3, 1.0 / 3);
  EstimatedParams on_before = doc.estimate_on_face(PaneId::A, 100, b, r);
  EXPECT_DOUBLE_EQ(on_before.sigma_s, estimate_parameters(doc.original(), 100, b, r).sigma_s);
  EstimatedParams on_after = doc.estimate_on_face(PaneId::B, 100, b, r);
  EXPECT_DOUBLE_EQ(on_after.sigma_s, estimate_parameters(current(doc), 100, b, r).sigma_s);
  EXPECT_NE(on_before.sigma_s, on_after.sigma_s);

  doc.default_parameters();
  EXPECT_DOUBLE_EQ(doc.params().sigma_c, doc.mean_edge());
}

TEST(Document, StepNeedsPositiveSigmas) {
  Document doc;
  std::string why;
  EXPECT_FALSE(doc.can_step(why));
  doc = loaded();
  doc.params().sigma_s = 0;
  EXPECT_FALSE(doc.can_step(why));
  EXPECT_NE(why.find("σs"), std::string::npos);
  doc.params().adaptive = true;  // adaptive mode picks its own
  EXPECT_TRUE(doc.can_step(why));
}

TEST(Document, SavedIterationIsTheLastSave) {
  Document doc = loaded();
  EXPECT_EQ(doc.saved_iteration(), -1);
  step(doc);
  step(doc);
  auto path = std::filesystem::temp_directory_path() / "bmd-document-saved.ply";
  std::filesystem::remove(path);
  doc.save(path, false);
  step(doc);
  EXPECT_EQ(doc.saved_iteration(), 2);
  EXPECT_EQ(doc.saved_path().filename(), "bmd-document-saved.ply");
  EXPECT_TRUE(doc.unsaved());
  std::filesystem::remove(path);
}

TEST(Document, StepsFollowUndoRedoAndReset) {
  Document doc = loaded();
  step(doc);
  const double first = doc.params().sigma_s;
  doc.params().sigma_s *= 0.5;
  step(doc);
  ASSERT_EQ(doc.steps().size(), 2u);
  EXPECT_EQ(doc.steps()[0].bilateral.sigma_s, first);
  EXPECT_EQ(doc.steps()[1].bilateral.sigma_s, first * 0.5);
  ASSERT_TRUE(doc.undo());
  EXPECT_EQ(doc.steps().size(), 1u);
  ASSERT_TRUE(doc.redo());
  EXPECT_EQ(doc.steps().size(), 2u);
  ASSERT_TRUE(doc.reset());
  EXPECT_TRUE(doc.steps().empty());
  EXPECT_FALSE(doc.last_stats());
  ASSERT_TRUE(doc.undo());  // the reset undone: both steps are back
  EXPECT_EQ(doc.steps().size(), 2u);
  EXPECT_TRUE(doc.last_stats());
}

TEST(Document, LargeStepIsFlagged) {
  Document doc = loaded();
  step(doc);  // the first step may move an outlier of the noise by ~1 mean edge
  step(doc);
  EXPECT_FALSE(doc.last_step_too_large());  // defaults, second step: small moves
  doc.params().sigma_s = 50 * doc.mean_edge();  // offsets never damped: vertices jump
  doc.params().sigma_c = 3 * doc.mean_edge();
  doc.params().rho = 0.5 * doc.mean_edge();  // ... by more than half of a small rho
  step(doc);
  ASSERT_TRUE(doc.last_stats());
  EXPECT_GT(doc.last_stats()->max_displacement, 0.25 * doc.mean_edge());
  EXPECT_TRUE(doc.last_step_too_large());
}

// "Copy as command" gives the viewer's mesh bit for bit, also when the
// parameters changed between steps (two chained commands).
TEST(Document, CommandReproducesTheSteps) {
  const std::string bmd = BMD_CLI;
  if (bmd.empty()) GTEST_SKIP() << "the bmd CLI is not built";
  Document doc = loaded();
  step(doc);
  step(doc);
  doc.params().sigma_s *= 0.6;
  doc.params().preserve_volume = true;
  step(doc);
  auto dir = std::filesystem::temp_directory_path() / "bmd-document-command";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto out = dir / "out.ply";
  const std::string cmd = denoise_command(doc.path(), doc.steps(), doc.mean_edge(), out, bmd);
  EXPECT_NE(cmd.find("--iterations 2"), std::string::npos) << cmd;
  EXPECT_NE(cmd.find(" && "), std::string::npos) << cmd;
  EXPECT_NE(cmd.find("--preserve-volume --iterations 1 --overwrite)"), std::string::npos) << cmd;
  // Twice: the second run replaces the file, and no intermediate stays behind.
  for (int run = 0; run < 2; ++run) ASSERT_EQ(std::system((cmd + " > /dev/null").c_str()), 0) << cmd;
  std::vector<std::string> left;
  for (const auto& e : std::filesystem::directory_iterator(dir)) left.push_back(e.path().filename().string());
  EXPECT_EQ(left, std::vector<std::string>{"out.ply"});
  Mesh m = load_mesh(out);
  ASSERT_EQ(m.n_vertices(), current(doc).n_vertices());
  std::size_t differ = 0;
  for (auto v : m.vertices())
    if (m.point(v) != current(doc).point(v)) ++differ;
  EXPECT_EQ(differ, 0u);
  std::filesystem::remove_all(dir);
}

TEST(CommandLine, QuotesWhatTheShellWouldSplit) {
  EXPECT_EQ(shell_quote("/data/mesh.obj"), "/data/mesh.obj");
  EXPECT_EQ(shell_quote("my mesh.obj"), "'my mesh.obj'");
  EXPECT_EQ(shell_quote("it's.obj"), "'it'\\''s.obj'");
}

// A | B: each pane its own method, result and history.
TEST(Document, PanesStepAndUndoOnTheirOwn) {
  Document doc = loaded();
  EXPECT_EQ(doc.active(), PaneId::B);
  EXPECT_TRUE(doc.pane(PaneId::A).method.as_loaded());
  step(doc);  // B: bilateral
  doc.set_active(PaneId::A);
  std::string why;
  EXPECT_FALSE(doc.can_step(why));
  EXPECT_EQ(why, "this pane shows the mesh as loaded: choose a method for it");
  doc.method().choose("taubin");
  step(doc);
  step(doc);
  EXPECT_EQ(doc.iteration(PaneId::A), 2);
  EXPECT_EQ(doc.iteration(PaneId::B), 1);
  EXPECT_NE(doc.pane(PaneId::A).positions_hash, doc.pane(PaneId::B).positions_hash);
  const auto b_hash = doc.pane(PaneId::B).positions_hash;
  ASSERT_TRUE(doc.undo());  // A only
  EXPECT_EQ(doc.iteration(PaneId::A), 1);
  EXPECT_EQ(doc.pane(PaneId::B).positions_hash, b_hash);
  // Swap: contents trade places, the active pane follows its content.
  doc.swap_panes();
  EXPECT_EQ(doc.active(), PaneId::B);
  EXPECT_TRUE(doc.method().is("taubin"));
  EXPECT_EQ(doc.pane(PaneId::A).positions_hash, b_hash);
  doc.copy_parameters_to_other();
  EXPECT_TRUE(doc.pane(PaneId::A).method.is("taubin"));
  EXPECT_EQ(doc.iteration(PaneId::A), 1);  // its result stays
}

// Every method of the panel runs in a pane, and its command reproduces it.
TEST(Document, CommandReproducesOtherMethods) {
  const std::string bmd = BMD_CLI;
  if (bmd.empty()) GTEST_SKIP() << "the bmd CLI is not built";
  Document doc = loaded();
  doc.method().choose("taubin");
  step(doc);
  step(doc);
  doc.method().choose("jones");
  doc.method().own().set("sigma-f-edges", 1.5);
  step(doc);
  doc.method().choose("implicit");
  step(doc);
  doc.method().choose("normal-bilateral");
  doc.method().own().set("normal-iterations", 5);
  doc.method().own().set("vertex-iterations", 3);
  step(doc);
  doc.method().choose("laplacian");
  step(doc);
  auto dir = std::filesystem::temp_directory_path() / "bmd-document-methods";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  const auto out = dir / "out.ply";
  const std::string cmd = denoise_command(doc.path(), doc.steps(), doc.mean_edge(), out, bmd);
  for (const char* m : {"--method taubin", "--method jones", "--method implicit", "--method normal-bilateral",
                        "--method laplacian"})
    EXPECT_NE(cmd.find(m), std::string::npos) << m << " in " << cmd;
  ASSERT_EQ(std::system((cmd + " > /dev/null").c_str()), 0) << cmd;
  Mesh m = load_mesh(out);
  std::size_t differ = 0;
  for (auto v : m.vertices())
    if (m.point(v) != current(doc).point(v)) ++differ;
  EXPECT_EQ(differ, 0u);
  std::filesystem::remove_all(dir);
}

TEST(Overlay, ValuesScalesAndLegends) {
  Document doc = loaded();
  const OverlayRanges ranges{2.f, 30.f, 0.5f};
  // Pane A as loaded: no displacement anywhere; the curvature is the render arrays'.
  const Overlay d0 = make_overlay(OverlayKind::Displacement, doc, PaneId::A, ranges);
  ASSERT_EQ(d0.values.size(), 6475u);
  EXPECT_EQ(*std::max_element(d0.values.begin(), d0.values.end()), 0.f);
  EXPECT_EQ(d0.scale, OverlayScale::Sequential);
  EXPECT_EQ(d0.ticks, (std::array<std::string, 3>{"0.5", "0.25", "0"}));
  const Overlay h = make_overlay(OverlayKind::Curvature, doc, PaneId::A, ranges);
  EXPECT_EQ(h.values, doc.before().curvature);
  EXPECT_EQ(h.ticks, (std::array<std::string, 3>{"2", "0", "-2"}));
  // Not judged: the normal error and the crossings are "not yet" (NaN, grey).
  for (OverlayKind k : {OverlayKind::NormalError, OverlayKind::SelfIntersections}) {
    const Overlay o = make_overlay(k, doc, PaneId::A, ranges);
    ASSERT_EQ(o.values.size(), 6475u);
    EXPECT_TRUE(std::all_of(o.values.begin(), o.values.end(), [](float v) { return std::isnan(v); }));
  }
  EXPECT_EQ(overlay_legend(OverlayKind::SelfIntersections, ranges).ticks[0], "crossing");
  // After a step on pane B its displacement is |p - p0| in mean edges, in slot order.
  doc.set_active(PaneId::B);
  step(doc);
  const Overlay d1 = make_overlay(OverlayKind::Displacement, doc, PaneId::B, ranges);
  const Mesh& now = doc.pane(PaneId::B).current ? *doc.pane(PaneId::B).current : current(doc);
  for (int v : {0, 100, 6474}) {
    const float want = float((now.point(Mesh::VertexHandle(v)) - doc.original().point(Mesh::VertexHandle(v))).norm() /
                             doc.mean_edge());
    EXPECT_EQ(d1.values[std::size_t(doc.slot_of(v))], want) << v;
  }
  EXPECT_GT(*std::max_element(d1.values.begin(), d1.values.end()), 0.f);
  std::vector<std::uint8_t> rgba;
  overlay_rgba(d1, rgba);
  EXPECT_EQ(rgba.size(), 4u * 6475u);
}

// View > Flip orientation: a flag of the document, undoable in the active
// pane's history, that the save, the curvature's sign and "Copy as command"
// follow; the steps themselves do not depend on it.
TEST(Document, FlipOrientationIsUndoableAndKeptOnSave) {
  const auto dir = std::filesystem::temp_directory_path() / "bmd-document-flip";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Document doc = loaded();
  const double v0 = doc.volume0();
  ASSERT_GT(v0, 0);
  const std::vector<float> h0 = make_overlay(OverlayKind::Curvature, doc, PaneId::B, {2.f, 30.f, 0.5f}).values;
  step(doc);
  doc.flip_orientation();
  EXPECT_TRUE(doc.flipped());
  EXPECT_EQ(doc.oriented_volume0(), -v0);
  EXPECT_TRUE(doc.unsaved(PaneId::A));  // the pane as loaded too: its file has the other orientation
  EXPECT_TRUE(doc.undo_is_flip());
  EXPECT_EQ(doc.undo_depth(), 2u);
  EXPECT_EQ(doc.iteration(), 1);
  // The mean curvature changes sign with the orientation.
  doc.take_changes();
  const std::vector<float> h1 = make_overlay(OverlayKind::Curvature, doc, PaneId::A, {2.f, 30.f, 0.5f}).values;
  ASSERT_EQ(h1.size(), h0.size());
  for (std::size_t i = 0; i < h0.size(); ++i) ASSERT_EQ(h1[i], -h0[i]) << i;
  // A step after the flip runs as before it, and the save writes the faces turned.
  step(doc);
  const std::vector<Vec3> after = positions(current(doc));
  EXPECT_TRUE(doc.save(dir / "out.ply", false).empty());
  EXPECT_FALSE(doc.unsaved(PaneId::B));
  const Mesh back = load_mesh(dir / "out.ply");
  EXPECT_NEAR(signed_volume(back).volume, -signed_volume(current(doc)).volume, 1e-9 * std::abs(v0));
  EXPECT_EQ(positions(back), after);
  // Undo: the step, then the flip; redo brings the flip back.
  EXPECT_TRUE(doc.undo());
  EXPECT_TRUE(doc.flipped());
  EXPECT_EQ(doc.iteration(), 1);
  EXPECT_TRUE(doc.undo());
  EXPECT_FALSE(doc.flipped());
  EXPECT_EQ(doc.iteration(), 1);
  EXPECT_TRUE(doc.redo_is_flip());
  EXPECT_TRUE(doc.redo());
  EXPECT_TRUE(doc.flipped());
  // "Copy as command" writes the faces turned too.
  const std::string cmd = denoise_command(doc.path(), doc.steps(), doc.mean_edge(), dir / "c.ply", "bmd", doc.flipped());
  EXPECT_NE(cmd.find(" --flip-orientation --overwrite"), std::string::npos) << cmd;
  std::filesystem::remove_all(dir);
}

// The selection goes with the mesh in a PLY (vertex property `selected`)
// and comes back with it; a format that cannot hold it says so.
TEST(Document, SelectionIsSavedWithThePlyAndReadBack) {
  const auto dir = std::filesystem::temp_directory_path() / "bmd-document-selection";
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  Document doc = loaded();
  const Vec3 centre = doc.original().point(Mesh::VertexHandle(100));
  doc.paint_selection(PaneId::A, centre, 3 * doc.mean_edge(), true);
  const std::vector<char> painted = doc.selection();
  const std::size_t n = doc.selected_count();
  ASSERT_GT(n, 5u);
  EXPECT_TRUE(doc.save(dir / "sel.ply", false).empty());
  EXPECT_EQ(doc.save(dir / "sel.obj", false),
            std::vector<std::string>{"OBJ output does not carry the selection (" + std::to_string(n) +
                                     " vertices): save it as a region file, or the mesh as PLY"});
  EXPECT_EQ(doc.save_loss(dir / "x.off"), "OFF output does not carry the selection (" + std::to_string(n) +
                                              " vertices): save it as a region file, or the mesh as PLY");
  EXPECT_FALSE(doc.selection_unsaved());  // sel.ply holds it
  doc.grow_selection();
  EXPECT_TRUE(doc.selection_unsaved());
  EXPECT_FALSE(doc.save(dir / "sel2.obj", false).empty());  // which cannot hold it
  EXPECT_TRUE(doc.selection_unsaved());
  EXPECT_TRUE(doc.save(dir / "sel2.ply", false).empty());
  EXPECT_FALSE(doc.selection_unsaved());
  doc.grow_selection();
  EXPECT_TRUE(doc.selection_unsaved());
  EXPECT_TRUE(doc.unsaved());
  doc.save_region(dir / "sel.region", false);
  EXPECT_FALSE(doc.selection_unsaved());
  Document again = loaded(dir / "sel.ply");
  EXPECT_FALSE(again.unsaved());
  EXPECT_EQ(again.selection(), painted);
  // Cleared in the file that had one: the property is written with zeros.
  again.clear_selection();
  EXPECT_TRUE(again.save(dir / "cleared.ply", false).empty());
  EXPECT_EQ(loaded(dir / "cleared.ply").selected_count(), 0u);
  std::ifstream cleared(dir / "cleared.ply");
  const std::string text((std::istreambuf_iterator<char>(cleared)), std::istreambuf_iterator<char>());
  EXPECT_NE(text.find("property uchar selected\n"), std::string::npos);
  std::filesystem::remove_all(dir);
}
