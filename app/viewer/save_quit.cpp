// Open, save and quit with unsaved changes: the questions and what happens
// after each answer (nothing is lost: a failed save keeps the mesh open).
#include "viewer.h"

#include "core/errors.h"

namespace bmd::viewer {

void Viewer::request_open(const std::string& path) {
  if (s_.doc.unsaved() && !opt_.no_confirm) {
    s_.dialog.pending = PendingAction::Open;
    s_.dialog.pending_path = path;
    s_.dialog.popup_to_open = "Unsaved changes";
    return;
  }
  start_load(path);
}

void Viewer::request_quit() {
  if (s_.doc.unsaved() && !opt_.no_confirm && !scripted_) {
    s_.dialog.pending = PendingAction::Quit;
    s_.dialog.popup_to_open = "Unsaved changes";
    return;
  }
  s_.quit = true;
}

bool Viewer::save_mesh_to(const std::string& path, bool overwrite) {
  try {
    // The file says how it was made: the iteration and the command that
    // reproduces it, so a saved result can be made again.
    std::vector<std::string> comment = {"made by bmd-studio " BMD_VERSION,
                                        "input: " + s_.doc.path().filename().string(),
                                        std::string("pane ") + (s_.doc.active() == PaneId::A ? "A" : "B") +
                                            ", iteration " + std::to_string(s_.doc.iteration())};
    const auto& steps = s_.doc.steps();
    for (std::size_t i = 0; i < steps.size();) {  // a run of equal steps is one line
      std::size_t j = i + 1;
      while (j < steps.size() && same_step(steps[j], steps[i])) ++j;
      comment.push_back("steps " + std::to_string(i + 1) + "-" + std::to_string(j) + ": " +
                        method_summary(steps[i], s_.doc.mean_edge()));
      i = j;
    }
    if (const std::string cmd = reproduce_command(); !cmd.empty()) comment.push_back("reproduce: " + cmd);
    const std::vector<std::string> notes = s_.doc.save(path, overwrite, std::move(comment));
    s_.dialog.save_dir = s_.doc.saved_path().parent_path();
    std::string status = "Saved " + path + " (iteration " + std::to_string(s_.doc.iteration()) + ")";
    for (const auto& n : notes) status += "; " + n;
    set_status(status);
    return true;
  } catch (const Error& e) {
    s_.dialog.failed_save_path = path;
    set_status(std::string("Save failed: ") + e.what(), true);
    s_.dialog.error_message = std::string("Could not save the mesh.\n\n") + e.what();
    s_.dialog.popup_to_open = "Error";
    return false;
  }
}

// "Save first..." in the unsaved-changes question leaves its Quit or Open
// pending: done once the save succeeded, dropped if it failed or was cancelled
// (the mesh stays open, nothing is lost).
void Viewer::save_dialog_closed(bool saved) {
  const PendingAction action = s_.dialog.pending;
  s_.dialog.pending = PendingAction::None;
  if (!saved || action == PendingAction::None) {
    if (action != PendingAction::None)
      set_status(action == PendingAction::Quit ? "Not saved: quit cancelled" : "Not saved: open cancelled");
    return;
  }
  if (action == PendingAction::Quit) s_.quit = true;
  else if (action == PendingAction::Open) start_load(s_.dialog.pending_path);
}

}  // namespace bmd::viewer
