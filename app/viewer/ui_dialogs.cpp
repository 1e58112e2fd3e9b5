// The ImGui dialogs: open (with a small file browser), save, unsaved
// changes, error. They open from UI code only (popup_to_open), and see Enter
// and Escape through the viewer's own key queue.
#include "viewer.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cctype>
#include <filesystem>
#include <vector>

namespace bmd::viewer {

namespace {

bool is_mesh_file(const std::filesystem::path& p) {
  std::string e = p.extension().string();
  std::transform(e.begin(), e.end(), e.begin(), [](unsigned char c) { return char(std::tolower(c)); });
  return e == ".obj" || e == ".ply" || e == ".off" || e == ".stl";
}


}  // namespace

void Viewer::ui_open_dialog() {
  ImGui::SetNextItemWidth(-1);
  bool enter =
      ImGui::InputText("##path", &s_.dialog.open_path, ImGuiInputTextFlags_EnterReturnsTrue) || s_.input.key_enter;
  std::error_code ec;
  ImGui::TextDisabled("%s", s_.dialog.browse_dir.string().c_str());
  ImGui::BeginChild("##browser", ImVec2(560 * content_scale_, 260 * content_scale_), true);
  if (ImGui::Selectable("..", false, ImGuiSelectableFlags_DontClosePopups))
    s_.dialog.browse_dir = s_.dialog.browse_dir.parent_path();
  std::vector<std::filesystem::directory_entry> dirs, files;
  for (auto it = std::filesystem::directory_iterator(s_.dialog.browse_dir, ec);
       !ec && it != std::filesystem::directory_iterator(); it.increment(ec)) {
    const auto& e = *it;
    std::string name = e.path().filename().string();
    if (name.empty() || name[0] == '.') continue;
    if (e.is_directory(ec)) dirs.push_back(e);
    else if (is_mesh_file(e.path())) files.push_back(e);
  }
  auto by_name = [](const auto& a, const auto& b) { return a.path().filename() < b.path().filename(); };
  std::sort(dirs.begin(), dirs.end(), by_name);
  std::sort(files.begin(), files.end(), by_name);
  std::filesystem::path go_into;
  for (const auto& d : dirs)
    if (ImGui::Selectable((d.path().filename().string() + "/").c_str(), false, ImGuiSelectableFlags_DontClosePopups))
      go_into = d.path();
  for (const auto& f : files) {
    bool sel = s_.dialog.open_path == f.path().string();
    if (ImGui::Selectable(f.path().filename().string().c_str(), sel,
                          ImGuiSelectableFlags_DontClosePopups | ImGuiSelectableFlags_AllowDoubleClick)) {
      s_.dialog.open_path = f.path().string();
      if (ImGui::IsMouseDoubleClicked(0)) enter = true;
    }
  }
  if (!go_into.empty()) s_.dialog.browse_dir = go_into;
  ImGui::EndChild();
  if (!s_.dialog.recent.empty()) {
    ImGui::TextDisabled("recent");
    for (const auto& r : s_.dialog.recent)
      if (ImGui::Selectable(r.c_str(), false, ImGuiSelectableFlags_DontClosePopups)) s_.dialog.open_path = r;
  }
  if (ImGui::Button("Open", ImVec2(120 * content_scale_, 0)) || enter) {
    if (!s_.dialog.open_path.empty()) {
      ImGui::CloseCurrentPopup();
      request_open(s_.dialog.open_path);
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Cancel", ImVec2(120 * content_scale_, 0))) ImGui::CloseCurrentPopup();
}

void Viewer::ui_dialogs() {
  if (!s_.dialog.popup_to_open.empty()) {
    if (s_.dialog.popup_to_open == "Save mesh" && s_.doc.has_mesh()) {
      std::filesystem::path p = s_.doc.path();
      s_.dialog.save_path = (p.parent_path() / (p.stem().string() + "-denoised" + p.extension().string())).string();
      s_.dialog.confirm_overwrite_save = false;
    }
    if (s_.dialog.popup_to_open == "Open mesh" && s_.dialog.open_path.empty() && s_.doc.has_mesh())
      s_.dialog.browse_dir = s_.doc.path().parent_path();
    if (s_.dialog.popup_to_open != "Save mesh" || s_.doc.has_mesh()) ImGui::OpenPopup(s_.dialog.popup_to_open.c_str());
    s_.dialog.popup_to_open.clear();
    s_.input.key_enter = s_.input.key_escape = s_.input.key_save = false;  // keys from before the dialog are not for it
  }
  s_.dialog.open_dialog.clear();
  ImVec2 centre = ImGui::GetMainViewport()->GetCenter();
  const ImGuiWindowFlags f = ImGuiWindowFlags_AlwaysAutoResize;

  ImGui::SetNextWindowPos(centre, ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal("Open mesh", nullptr, f)) {
    s_.dialog.open_dialog = "Open mesh";
    ui_open_dialog();
    if (s_.input.key_escape) ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }

  ImGui::SetNextWindowPos(centre, ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal("Save mesh", nullptr, f)) {
    s_.dialog.open_dialog = "Save mesh";
    ImGui::TextUnformatted("Save the current iteration to (format from the extension: obj, ply, off, stl):");
    ImGui::SetNextItemWidth(520 * content_scale_);
    ImGui::InputText("##save", &s_.dialog.save_path);
    std::error_code ec;
    bool exists = std::filesystem::exists(s_.dialog.save_path, ec);
    if (exists && !s_.dialog.confirm_overwrite_save) {
      ImGui::TextColored(ImVec4(1, 0.7f, 0.3f, 1), "This file exists.");
    }
    if (exists && s_.dialog.confirm_overwrite_save) {
      ImGui::TextColored(ImVec4(1, 0.5f, 0.4f, 1), "Replace the existing file?");
      if (ImGui::Button("Replace")) {
        save_dialog_closed(save_mesh_to(s_.dialog.save_path, true));
        ImGui::CloseCurrentPopup();
      }
      ImGui::SameLine();
      if (ImGui::Button("Back") || s_.input.key_escape) s_.dialog.confirm_overwrite_save = false;
    } else {
      if (ImGui::Button("Save", ImVec2(120 * content_scale_, 0)) || s_.input.key_enter) {
        if (exists) {
          s_.dialog.confirm_overwrite_save = true;  // ask first: never overwrite silently
        } else {
          save_dialog_closed(save_mesh_to(s_.dialog.save_path, false));
          ImGui::CloseCurrentPopup();
        }
      }
      ImGui::SameLine();
      if (ImGui::Button("Cancel", ImVec2(120 * content_scale_, 0)) || s_.input.key_escape) {
        save_dialog_closed(false);
        ImGui::CloseCurrentPopup();
      }
    }
    ImGui::EndPopup();
  }

  ImGui::SetNextWindowPos(centre, ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal("Unsaved changes", nullptr, f)) {
    s_.dialog.open_dialog = "Unsaved changes";
    // Since the last save, not since the load: after saving iteration 3 and
    // stepping twice, it is iterations 4 and 5 that would be lost.
    if (s_.doc.saved_iteration() < 0)
      ImGui::Text("Iteration %d is not saved: nothing was saved since the mesh was opened.", s_.doc.iteration());
    else
      ImGui::Text("Iteration %d is not saved: the last save holds iteration %d\n(%s).", s_.doc.iteration(),
                  s_.doc.saved_iteration(), s_.doc.saved_path().filename().string().c_str());
    ImGui::TextUnformatted(s_.dialog.pending == PendingAction::Quit ? "Quit anyway?" : "Open another mesh anyway?");
    if (ImGui::Button("Discard", ImVec2(120 * content_scale_, 0))) {
      ImGui::CloseCurrentPopup();
      if (s_.dialog.pending == PendingAction::Quit) s_.quit = true;
      else if (s_.dialog.pending == PendingAction::Open) start_load(s_.dialog.pending_path);
      s_.dialog.pending = PendingAction::None;
    }
    ImGui::SameLine();
    // Keeps the pending action: the save dialog carries it out once saved.
    if (ImGui::Button("Save first...", ImVec2(120 * content_scale_, 0)) || s_.input.key_save) {
      ImGui::CloseCurrentPopup();
      s_.dialog.popup_to_open = "Save mesh";
    }
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("Ctrl+S");
    ImGui::SameLine();
    // Escape cancels; Enter does nothing here, discarding work needs a click.
    if (ImGui::Button("Cancel", ImVec2(120 * content_scale_, 0)) || s_.input.key_escape) {
      ImGui::CloseCurrentPopup();
      s_.dialog.pending = PendingAction::None;
    }
    ImGui::EndPopup();
  }

  ImGui::SetNextWindowPos(centre, ImGuiCond_Appearing, ImVec2(0.5f, 0.5f));
  if (ImGui::BeginPopupModal("Error", nullptr, f)) {
    s_.dialog.open_dialog = "Error";
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 36.f);
    ImGui::TextUnformatted(s_.dialog.error_message.c_str());
    ImGui::PopTextWrapPos();
    if (ImGui::Button("OK", ImVec2(120 * content_scale_, 0)) || s_.input.key_enter || s_.input.key_escape)
      ImGui::CloseCurrentPopup();
    ImGui::EndPopup();
  }
  s_.input.key_enter = s_.input.key_escape = s_.input.key_save = false;
}

}  // namespace bmd::viewer
