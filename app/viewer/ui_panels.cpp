// The ImGui panels: menu bar, side panel (pick, filter parameters,
// iterations, view, screenshot) and status bar. Every widget reads and writes
// ViewerState; actions go through Viewer methods (commands.cpp).
#include "viewer.h"

#include "colormap.h"

#include "core/errors.h"

#include <imgui.h>
#include <imgui_stdlib.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bmd::viewer {

namespace {

void help_marker(const char* text) {
  ImGui::SameLine();
  ImGui::TextDisabled("(?)");
  if (ImGui::IsItemHovered()) {
    ImGui::BeginTooltip();
    ImGui::PushTextWrapPos(ImGui::GetFontSize() * 28.f);
    ImGui::TextUnformatted(text);
    ImGui::PopTextWrapPos();
    ImGui::EndTooltip();
  }
}

void tooltip(const char* text) {
  if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", text);
}

bool input_double(const char* label, double* v, double speed, double min, double max, const char* fmt = "%.5g") {
  return ImGui::DragScalar(label, ImGuiDataType_Double, v, float(speed), &min, &max, fmt,
                           ImGuiSliderFlags_AlwaysClamp);
}

}  // namespace

void Viewer::build_ui() {
  ui_menu();
  ui_status_bar();
  ui_panel();
  ui_dialogs();
}

void Viewer::ui_menu() {
  // Esc closes an open menu (ImGui's own menus ignore it without keyboard
  // navigation, and an open menu blocks the hovers under it).
  auto esc_closes = [&] {
    if (s_.input.key_escape) ImGui::CloseCurrentPopup();
  };
  s_.view.menu_open = false;
  if (ImGui::BeginMainMenuBar()) {
    const bool file = ImGui::BeginMenu("File");
    if (!file) remember_widget("menu_file");  // the header, while closed
    if (file) {
      s_.view.menu_open = true;
      esc_closes();
      if (ImGui::MenuItem("Open...", "Ctrl+O")) s_.dialog.popup_to_open = "Open mesh";
      if (ImGui::BeginMenu("Open recent", !s_.dialog.recent.empty())) {
        for (const auto& r : s_.dialog.recent)
          if (ImGui::MenuItem(r.c_str())) request_open(r);
        ImGui::EndMenu();
      }
      if (ImGui::MenuItem("Save mesh as...", "Ctrl+S", false, s_.doc.has_mesh())) s_.dialog.popup_to_open = "Save mesh";
      if (ImGui::MenuItem("Load reference...", nullptr, false, s_.doc.has_mesh() && !s_.work.job)) {
        s_.judge.reference_dialog = true;
        s_.dialog.popup_to_open = "Open mesh";
      }
      ImGui::Separator();
      if (ImGui::MenuItem("Save screenshot", "F12", false, s_.doc.has_mesh())) s_.shot.requested = true;
      ImGui::Separator();
      if (ImGui::MenuItem("Quit", "Ctrl+Q")) request_quit();
      ImGui::EndMenu();
    }
    const bool view = ImGui::BeginMenu("View");
    if (!view) remember_widget("menu_view");
    if (view) {
      s_.view.menu_open = true;
      esc_closes();
      ImGui::MenuItem("Split A | B", nullptr, &s_.view.split);
      ImGui::MenuItem("Flat shading", nullptr, &s_.view.flat_shading);
      ImGui::MenuItem("Wireframe", nullptr, &s_.view.wireframe);
      ImGui::MenuItem("Overlay on pane A", nullptr, &s_.view.overlay_before);
      ImGui::MenuItem("Overlay on pane B", nullptr, &s_.view.overlay_after);
      if (ImGui::MenuItem("Flip orientation", nullptr, s_.doc.flipped(), s_.doc.has_mesh() && !s_.work.job))
        flip_orientation();
      remember_widget("menu_flip_orientation");
      ImGui::Separator();
      if (ImGui::MenuItem("Fit view", "F")) fit_view();
      ImGui::MenuItem("Show panels", "Tab", &s_.view.show_ui);
      ImGui::EndMenu();
    }
    const bool help = ImGui::BeginMenu("Help");
    if (!help) remember_widget("menu_help");
    if (help) {
      s_.view.menu_open = true;
      esc_closes();
      ImGui::TextUnformatted(
          "Left drag: rotate     Right/middle drag: pan     Wheel: zoom at cursor\n"
          "Double-click: set rotation centre     F: fit view     Tab: hide panels\n"
          "Ctrl+left drag (or Pick mode): pick centre and radius for σc, σs\n"
          "B: brush for a region (Denoise > Region); Ctrl+drag unpaints\n"
          "Space: one step     Ctrl+Z / Ctrl+Y: undo / redo     Esc: stop\n"
          "F12: screenshot     Ctrl+S: save mesh     Ctrl+O: open     Ctrl+Q: quit");
      ImGui::EndMenu();
    }
    s_.view.menu_h = ImGui::GetWindowSize().y;
    ImGui::EndMainMenuBar();
  }
}

void Viewer::ui_status_bar() {
  ImGuiIO& io = ImGui::GetIO();
  float h = ImGui::GetFrameHeight() + ImGui::GetStyle().WindowPadding.y * 2;
  ImGui::SetNextWindowPos(ImVec2(0, io.DisplaySize.y - h));
  ImGui::SetNextWindowSize(ImVec2(io.DisplaySize.x, h));
  ImGuiWindowFlags f = ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
                       ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoFocusOnAppearing;
  ImGui::PushStyleColor(ImGuiCol_WindowBg, ImVec4(0.08f, 0.085f, 0.095f, 1.f));
  if (ImGui::Begin("##status", nullptr, f)) {
    if (s_.work.job) {
      ImGui::SetNextItemWidth(180 * content_scale_);
      char overlay[64];
      std::snprintf(overlay, sizeof overlay, "%.0f%%", double(s_.work.job->progress()) * 100);
      ImGui::ProgressBar(s_.work.job->progress(), ImVec2(180 * content_scale_, 0), overlay);
      ImGui::SameLine();
      ImGui::TextUnformatted(s_.work.job->label().c_str());
      if (*s_.work.job->phase()) {
        ImGui::SameLine();
        ImGui::TextDisabled("· %s", s_.work.job->phase());
      }
      ImGui::SameLine();
      ImGui::TextDisabled("|");
      if (s_.work.run_remaining > 0) {
        ImGui::SameLine();
        ImGui::Text("(%d more)", s_.work.run_remaining);
      }
      ImGui::SameLine();
    }
    char right[128] = "";
    if (s_.doc.has_mesh())
      std::snprintf(right, sizeof right, "iteration %d  ·  %zu vertices%s", s_.doc.iteration(),
                    s_.doc.n_vertices(), s_.doc.unsaved() ? "  ·  unsaved" : "");
    const float right_w = *right ? ImGui::CalcTextSize(right).x : 0.f;
    // A long status stops short of the right-hand label (it ran under it);
    // hovering shows it whole.
    const ImVec2 at = ImGui::GetCursorScreenPos();
    const float end = io.DisplaySize.x - right_w - 24;
    if (s_.status_is_error) ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.f, 0.45f, 0.4f, 1.f));
    ImGui::PushClipRect(at, ImVec2(std::max(end, at.x), at.y + h), true);
    ImGui::TextUnformatted(s_.status.c_str());
    ImGui::PopClipRect();
    if (s_.status_is_error) ImGui::PopStyleColor();
    if (ImGui::IsItemHovered() && at.x + ImGui::CalcTextSize(s_.status.c_str()).x > end)
      ImGui::SetTooltip("%s", s_.status.c_str());
    if (*right) {
      ImGui::SameLine(io.DisplaySize.x - right_w - 12);
      ImGui::TextDisabled("%s", right);
    }
  }
  s_.view.status_h = h;
  ImGui::End();
  ImGui::PopStyleColor();
}

void Viewer::ui_panel() {
  ImGuiIO& io = ImGui::GetIO();
  const float w = 330 * content_scale_;
  ImGui::SetNextWindowPos(ImVec2(0, s_.view.menu_h));
  ImGui::SetNextWindowSize(ImVec2(w, io.DisplaySize.y - s_.view.menu_h - s_.view.status_h));
  ImGuiWindowFlags f = ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoResize | ImGuiWindowFlags_NoCollapse |
                       ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoSavedSettings |
                       ImGuiWindowFlags_NoBringToFrontOnFocus;
  s_.view.panel_w = w;
  if (!ImGui::Begin("BMD Studio", nullptr, f)) {
    ImGui::End();
    return;
  }
  // Every row below is drawn whether or not it has something to say (a dash
  // when it has not): rows that came and went pushed the buttons under them
  // down by a line while the user aimed at them.
  const bool busy = s_.work.job != nullptr;
  const bool loading = busy && s_.work.job->kind() == Job::Kind::Load;

  // --- mesh ---
  if (s_.doc.has_mesh()) {
    ImGui::TextUnformatted(s_.doc.path().filename().string().c_str());
    if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", s_.doc.path().string().c_str());
    ImGui::TextDisabled("%zu vertices, %zu faces", s_.doc.n_vertices(), s_.doc.n_faces());
    ImGui::TextDisabled("mean edge %.4g, bbox diagonal %.4g", s_.doc.mean_edge(),
                        std::max((s_.doc.bbox_max() - s_.doc.bbox_min()).norm(), 2e-9));
  } else {
    ImGui::TextDisabled(busy ? "Loading..." : "No mesh");
    ImGui::TextDisabled(" ");
    ImGui::TextDisabled(" ");
  }
  ImGui::Separator();

  if (ImGui::BeginTabBar("##tabs")) {
    // --tab: the first frames select the tab asked for (a scripted screenshot of the Judge tab).
    auto first = [&](const char* name) {
      return (s_.frame < 2 && opt_.tab == name) ? ImGuiTabItemFlags_SetSelected : ImGuiTabItemFlags_None;
    };
    if (ImGui::BeginTabItem("Denoise", nullptr, first("denoise"))) {
      ImGui::BeginDisabled(!s_.doc.has_mesh() || loading);
      ui_pane_section();
      ui_pick_section();
      ui_parameters_section();
      ui_region_section();
      ui_iterations_section();
      ImGui::EndDisabled();
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("Judge", nullptr, first("judge"))) {
      ui_judge_tab();
      ImGui::EndTabItem();
    }
    if (ImGui::BeginTabItem("View", nullptr, first("view"))) {
      ui_view_section();
      ui_screenshot_section();
      ImGui::EndTabItem();
    }
    ImGui::EndTabBar();
  }
  ImGui::End();
}

void Viewer::ui_pick_section() {
  bool on = s_.pick.mode;
  if (on) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.85f, 0.55f, 0.10f, 1.f));
  if (ImGui::Button(on ? "Picking parameters (on)" : "Pick parameters", ImVec2(-1, 0))) s_.pick.mode = !on;
  if (on) ImGui::PopStyleColor();
  tooltip("Press on a region that should be smooth and drag outward: the radius becomes σc, "
          "σs is the spread of the offsets within it, ρ = 2σc.\n"
          "Holding Ctrl while pressing the left button does the same once. (P toggles.)");
  // Two rows, always: what the pick gave, and where it is (so `bmd denoise
  // --estimate-at-point` or "Copy as command" can reproduce it).
  ImGui::PushStyleColor(ImGuiCol_Text, ImGui::GetStyleColorVec4(ImGuiCol_TextDisabled));
  const double e = s_.doc.edge_unit();
  if (s_.pick.centre && s_.pick.estimate) {
    const EstimatedParams& est = *s_.pick.estimate;
    ImGui::Text("%s r = %.4g (%.2f e), σs = %.4g", s_.pick.dragging ? "live:" : "picked:", s_.pick.radius,
                s_.pick.radius / e, est.sigma_s);
    const glm::dvec3& c = s_.pick.centre->point;
    ImGui::Text("at (%.5g, %.5g, %.5g)", c.x, c.y, c.z);
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("The same estimate in batch:\nbmd estimate MESH --point %.17g,%.17g,%.17g --radius %.17g", c.x,
                        c.y, c.z, s_.pick.radius);
    ImGui::Text("%zu vertices, nearest vertex %d", est.neighbours, est.nearest_vertex);
  } else {
    ImGui::TextUnformatted(s_.pick.error.empty() ? "pick: none (Ctrl+drag a smooth region)" : s_.pick.error.c_str());
    ImGui::TextUnformatted(" ");
    ImGui::TextUnformatted(" ");
  }
  ImGui::PopStyleColor();
}

// The brush, the selection's edits, the region's border and its file.
void Viewer::ui_region_section() {
  const bool open = ImGui::CollapsingHeader("Region");
  remember_widget("region_header");
  if (!open) return;
  // One row: Brush, Lasso (one of them, or neither, is on), thru, the radius.
  auto tool = [&](const char* label, bool& on, bool& other, const char* widget, const char* tip) {
    const bool was = on;
    if (was) ImGui::PushStyleColor(ImGuiCol_Button, ImVec4(0.25f, 0.55f, 0.85f, 1.f));
    if (ImGui::Button(label, ImVec2(56 * content_scale_, 0))) {
      on = !was;
      if (on) other = false;
    }
    if (was) ImGui::PopStyleColor();
    remember_widget(widget);
    tooltip(tip);
    ImGui::SameLine();
  };
  tool("Brush", s_.brush.on, s_.brush.lasso, "region_brush",
       "Drag on the surface to select (Shift or nothing: add), Ctrl+drag to deselect. (B toggles.)");
  tool("Lasso", s_.brush.lasso, s_.brush.on, "region_lasso",
       "Drag around a part of the view to select what it encloses (Ctrl+drag: deselect). (L toggles.)");
  ImGui::Checkbox("thru", &s_.brush.through);
  remember_widget("region_through");
  tooltip("The lasso takes every vertex inside it, the hidden ones behind the surface too (off: only those you see)");
  ImGui::SameLine();
  ImGui::SetNextItemWidth(-1);
  ImGui::SliderFloat("##brush_r", &s_.brush.radius_edges, 0.5f, 30.f, "r %.1f e", ImGuiSliderFlags_Logarithmic);
  tooltip("The brush's radius in mean edges, measured in space around the point under the cursor");
  const float bw = (ImGui::GetContentRegionAvail().x - 4 * ImGui::GetStyle().ItemSpacing.x) / 5;
  bool changed = false;
  if (ImGui::Button("Clear", ImVec2(bw, 0))) s_.doc.clear_selection(), changed = true;
  ImGui::SameLine();
  if (ImGui::Button("Invert", ImVec2(bw, 0))) s_.doc.invert_selection(), changed = true;
  ImGui::SameLine();
  if (ImGui::Button("Grow", ImVec2(bw, 0))) s_.doc.grow_selection(), changed = true;
  tooltip("One ring of neighbours more");
  ImGui::SameLine();
  if (ImGui::Button("Shrink", ImVec2(bw, 0))) s_.doc.shrink_selection(), changed = true;
  tooltip("One ring of neighbours less");
  ImGui::SameLine();
  if (ImGui::Button("Part", ImVec2(bw, 0))) s_.doc.select_connected(), changed = true;
  tooltip("Every vertex connected to the selection (its connected components)");
  if (changed) refresh_highlight();
  Document::RegionSettings& r = s_.doc.region_settings();
  ImGui::Checkbox("steps only here", &r.enabled);
  remember_widget("region_enabled");
  tooltip("Steps move only the selected vertices (with the soft border); the rest stay bit-identical");
  ImGui::SameLine();
  ImGui::Checkbox("protect", &r.protect);
  tooltip("The inverse: everything but the selection is filtered");
  float border = float(r.border_edges);
  ImGui::SetNextItemWidth(-1);
  if (ImGui::SliderFloat("##border", &border, 0.f, 10.f, "border %.1f e")) r.border_edges = border;
  tooltip("Width of the soft border in mean edges, along the edges: weights fall smoothly from 1 to 0");
  ImGui::TextDisabled("%zu vertices selected%s", s_.doc.selected_count(),
                      s_.doc.region_file().empty() ? "" : ("; file " + s_.doc.region_file().filename().string()).c_str());
  if (s_.brush.path.empty() && s_.doc.has_mesh())
    s_.brush.path = (s_.doc.path().parent_path() / (s_.doc.path().stem().string() + ".region")).string();
  ImGui::SetNextItemWidth(-110 * content_scale_);
  ImGui::InputText("##region_path", &s_.brush.path);
  ImGui::SameLine();
  const bool save = ImGui::Button("Save");
  remember_widget("region_save");
  if (save) {
    try {
      s_.doc.save_region(s_.brush.path, true);
      set_status("Region saved: " + s_.brush.path + " (bmd denoise --region reads it)");
    } catch (const Error& e) {
      set_status(std::string("Region not saved: ") + e.what(), true);
    }
  }
  ImGui::SameLine();
  if (ImGui::Button("Load")) {
    try {
      s_.doc.load_region(s_.brush.path);
      refresh_highlight();
      set_status("Region loaded: " + std::to_string(s_.doc.selected_count()) + " vertices");
    } catch (const Error& e) {
      set_status(std::string("Region not loaded: ") + e.what(), true);
    }
  }
}

void Viewer::remember_widget(const char* name) {
  const ImVec2 a = ImGui::GetItemRectMin(), b = ImGui::GetItemRectMax();
  s_.widgets[name] = {a.x, a.y, b.x - a.x, b.y - a.y};
}

// Which pane the panel edits, and what it runs.
void Viewer::ui_pane_section() {
  const PaneId active = s_.doc.active();
  int a = active == PaneId::A ? 0 : 1;
  ImGui::TextUnformatted("edit pane");
  ImGui::SameLine();
  if (ImGui::RadioButton("A (left)", &a, 0)) s_.doc.set_active(PaneId::A);
  ImGui::SameLine();
  if (ImGui::RadioButton("B (right)", &a, 1)) s_.doc.set_active(PaneId::B);
  tooltip("The split view is A | B: each pane has its own method, parameters and undo history. The panel, Space, "
          "Undo and the pick act on the pane chosen here.");
  MethodParams& m = s_.doc.method();
  ImGui::SetNextItemWidth(-60 * content_scale_);
  // The chooser lists the registry (core/methods.h), after "as loaded". On
  // a pane with steps a change asks first: continue from its result, or
  // restart from the mesh as loaded (choose_method).
  const bool open = ImGui::BeginCombo("method", method_label(m));
  remember_widget("method_combo");
  if (open) {
    if (ImGui::Selectable("as loaded (no method)", m.as_loaded()) && !m.as_loaded()) choose_method(nullptr);
    for (const MethodInfo& info : methods()) {
      if (ImGui::Selectable(info.label.c_str(), m.method == &info) && m.method != &info) choose_method(&info);
      remember_widget(("method_item_" + info.name).c_str());
      if (ImGui::IsItemHovered()) ImGui::SetTooltip("%s", info.citation.c_str());
    }
    ImGui::EndCombo();
  }
  ImGui::BeginDisabled(s_.work.job != nullptr);
  if (ImGui::SmallButton("Swap A and B")) swap_panes();
  tooltip("The panes trade places: method, parameters, result and history");
  ImGui::SameLine();
  if (ImGui::SmallButton("Copy parameters to the other")) {
    s_.doc.copy_parameters_to_other();
    set_status(std::string("Copied ") + method_cli_name(m) + " parameters to pane " +
               (active == PaneId::A ? "B" : "A"));
  }
  ImGui::EndDisabled();
  tooltip("The other pane gets this pane's method and parameters (its result stays until it steps)");
  ImGui::BeginDisabled(s_.work.job != nullptr);
  if (ImGui::Button("Suggest")) start_suggest();
  remember_widget("suggest");
  ImGui::EndDisabled();
  tooltip("Without a reference: tries every method over a small grid of its parameters and iterations, ranks them "
          "by how well their face normals match a second noisy copy of the mesh (with the impulses repaired in that copy "
          "when the noise has impulses), and puts the best in pane B (bmd denoise --auto)");
  const std::size_t sample_above = sampled_above(suggest_params());
  if (s_.doc.has_mesh() && s_.doc.original().n_vertices() > sample_above) {
    ImGui::SameLine();
    bool confirm = s_.judge.suggest_confirm > 0;
    ImGui::BeginDisabled(s_.work.job != nullptr);
    constexpr int kConfirmed = 3;  // nearly the whole search's choice (docs/choosing-without-reference.md)
    if (ImGui::Checkbox("Confirm on the whole mesh", &confirm)) s_.judge.suggest_confirm = confirm ? kConfirmed : 0;
    remember_widget("suggest_confirm");
    ImGui::EndDisabled();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Above %zu vertices Suggest searches a sample of the mesh; this runs the sample's best %d "
                        "again on the whole mesh, which ranks them: a choice nearer the whole search's, in several "
                        "times the time (bmd denoise --auto --auto-confirm %d)",
                        sample_above, kConfirmed, kConfirmed);
  }
  if (suggest_around_offered()) {
    ImGui::BeginDisabled(s_.work.job != nullptr);
    ImGui::Checkbox("Suggest around the pick", &s_.judge.suggest_around_pick);
    remember_widget("suggest_around_pick");
    ImGui::EndDisabled();
    if (ImGui::IsItemHovered())
      ImGui::SetTooltip("Search on one patch of about %zu vertices around the pick's vertex (a region that matters) "
                        "instead of patches over the whole mesh; the choice applies to the whole mesh "
                        "(bmd denoise --auto --auto-around VERTEX)",
                        AutoParams{}.around_vertices);
  }
  if (const auto& sug = s_.judge.suggestion) {
    for (std::size_t i = 0; i < sug->ranked.size() && i < 4; ++i) {
      const AutoCandidate& c = sug->ranked[i];
      ImGui::TextDisabled("%zu. %s, %d it: score %.4f", i + 1, c.label.c_str(), c.iterations, c.score);
    }
    for (const std::string& f : sug->failed) ImGui::TextDisabled("left out: %s", f.c_str());
    ImGui::TextDisabled("score's noise: %s%s, jitter %.3f e",
                        sug->isotropic ? "every direction" : "along normals",
                        sug->ranking == NoiseModel::WithImpulses ? ", impulses repaired" : "",
                        sug->noise.mean_edge > 0 ? sug->tangential / sug->noise.mean_edge : 0.0);
    tooltip("A scanner's noise lies along its rays, not the surface's normals: where the vertices are jittered "
            "within the surface (jitter, in mean edges) about as much as across it, the noise the ranking adds "
            "to its two noisy copies goes in every direction, else along the normals");
  }
}

void Viewer::ui_parameters_section() {
  ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("Parameters")) return;
  MethodParams& m = s_.doc.method();
  ImGui::PushItemWidth(-110 * content_scale_);
  if (m.as_loaded()) ImGui::TextWrapped("This pane shows the mesh as loaded. Choose a method above to run one here.");
  else if (m.is("bilateral")) ui_bilateral_parameters();
  else ui_method_options(m.own());
  ImGui::PopItemWidth();
  if (!m.is("bilateral") && !m.as_loaded()) {
    if (ImGui::SmallButton("Defaults")) s_.doc.default_parameters();
    tooltip("This method's defaults, as bmd denoise --method uses them");
  }
}

// One widget per registry option: numbers with their unit ("e" for mean
// edges), counts, checkboxes, choices; the help text as the tooltip. A value
// out of range is not taken (the field shows the last valid one).
void Viewer::ui_method_options(MethodSettings& s) {
  for (const MethodOption& o : s.method()->options) {
    ImGui::PushID(o.key.c_str());
    const double v = s.get(o.key);
    switch (o.type) {
      case OptionType::Real: {
        double x = std::isnan(v) ? 0.0 : v;
        const char* fmt = o.unit == OptionUnit::MeanEdges ? "%.4g e" : "%.4g";
        ImGui::InputDouble(o.key.c_str(), &x, 0, 0, std::isnan(v) ? "default" : fmt);
        if (ImGui::IsItemDeactivatedAfterEdit() && o.valid(x)) s.set(o.key, x);
        if (ImGui::IsItemDeactivatedAfterEdit() && std::isnan(o.default_value) && x == 0) s.unset(o.key);
        break;
      }
      case OptionType::Count: {
        int x = int(v);
        if (ImGui::InputInt(o.key.c_str(), &x) && o.valid(x)) s.set(o.key, x);
        break;
      }
      case OptionType::Flag: {
        bool x = v != 0;
        if (ImGui::Checkbox(o.key.c_str(), &x)) s.set(o.key, x ? 1 : 0);
        break;
      }
      case OptionType::Choice: {
        int x = int(v);
        if (ImGui::BeginCombo(o.key.c_str(), o.choices[std::size_t(x)].c_str())) {
          for (std::size_t c = 0; c < o.choices.size(); ++c)
            if (ImGui::Selectable(o.choices[c].c_str(), int(c) == x)) s.set(o.key, double(c));
          ImGui::EndCombo();
        }
        break;
      }
    }
    help_marker((o.help + (o.type == OptionType::Real || o.type == OptionType::Count ? "; " + o.range_text() : "") +
                 (std::isnan(o.default_value) ? "; 0 = the default" : ""))
                    .c_str());
    ImGui::PopID();
  }
  if (s.method()->check) {
    try {
      s.method()->check(s);
    } catch (const std::exception& e) {
      ImGui::TextColored(ImVec4(1, 0.7f, 0.3f, 1), "%s", e.what());
    }
  }
}

void Viewer::ui_bilateral_parameters() {
  BilateralParams& p = s_.doc.params();
  const double e = s_.doc.edge_unit();
  // The value in model units, and beside it in mean edges: the unit the
  // defaults and the CLI's --*-edges options use.
  auto length_field = [&](const char* label, double* v, double speed) {
    char fmt[64];
    if (!s_.doc.has_mesh()) std::snprintf(fmt, sizeof fmt, "—");
    else std::snprintf(fmt, sizeof fmt, "%%.5g  (%.3g e)", *v / e);
    return input_double(label, v, e * speed, 0.0, e * 1000, fmt);
  };
  ImGui::PushItemWidth(-110 * content_scale_);
  ImGui::BeginDisabled(p.adaptive);
  length_field("σc closeness", &p.sigma_c, 0.01);
  help_marker("Spatial Gaussian, model units (in brackets: mean edges). From a pick: the radius.");
  length_field("σs similarity", &p.sigma_s, 0.005);
  help_marker("Offset (height) Gaussian, model units (in brackets: mean edges). From a pick: the standard "
              "deviation of the offsets from the tangent plane within the radius.");
  length_field("ρ radius", &p.rho, 0.01);
  help_marker("Neighbourhood radius, model units; 0 means 2σc (the paper's choice).");
  ImGui::EndDisabled();
  if (ImGui::SmallButton("ρ = 2σc")) p.rho = 2 * p.sigma_c;
  ImGui::SameLine();
  if (ImGui::SmallButton("Defaults")) s_.doc.default_parameters();
  tooltip("σc = 1 mean edge, ρ = 2σc, σs = 0.35 mean edge: the core's defaults, as bmd denoise uses them");
  ImGui::SliderInt("normal rings", &p.normal_rings, 1, 6);
  help_marker("Normals averaged over the k-ring: larger k for very noisy meshes.");
  int nb = p.neighbourhood == Neighbourhood::Connected ? 0 : 1;
  if (ImGui::Combo("neighbourhood", &nb, "connected (over edges)\0ball (all within ρ)\0"))
    p.neighbourhood = nb == 0 ? Neighbourhood::Connected : Neighbourhood::Ball;
  int nw = p.normal_weighting == NormalWeighting::Area ? 0 : 1;
  if (ImGui::Combo("normals", &nw, "area-weighted (paper)\0unit sum\0"))
    p.normal_weighting = nw == 0 ? NormalWeighting::Area : NormalWeighting::UnitSum;
  ImGui::PopItemWidth();
  ImGui::Checkbox("preserve volume", &p.preserve_volume);
  help_marker("Rescale about the centroid after each step so the enclosed volume stays (Desbrun et al.).");
  ImGui::SameLine();
  ImGui::Checkbox("adaptive", &p.adaptive);
  help_marker("Per vertex: σc = shortest incident edge, ρ = 2σc, σs from that "
              "neighbourhood. The fields above are then ignored.");
}

void Viewer::ui_iterations_section() {
  ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("Iterations")) return;
  const bool busy = s_.work.job != nullptr;
  ImGui::Text("iteration %d", s_.doc.iteration());
  ImGui::SameLine();
  if (ImGui::SmallButton("Copy as command")) copy_command();
  tooltip("Copy the `bmd denoise` command that gives this iteration's mesh, bit for bit, to the clipboard");
  ImGui::BeginDisabled(busy);
  if (ImGui::Button("Step")) start_step();
  tooltip("One bilateral step (Space)");
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button(s_.work.playing ? "Pause" : "Play")) {
    s_.work.playing = !s_.work.playing;
    s_.work.play_steps = 0;
    if (!s_.work.playing) s_.work.run_remaining = 0;
  }
  remember_widget("play");
  tooltip("Step continuously until a stop rule of the Judge tab fires, or its cap of steps");
  ImGui::SameLine();
  ImGui::BeginDisabled(busy || s_.work.playing);
  if (ImGui::Button("Run")) s_.work.run_remaining = std::max(0, s_.work.run_n);
  remember_widget("run");
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::SetNextItemWidth(105 * content_scale_);
  ImGui::InputInt("##runn", &s_.work.run_n, 1, 10);
  s_.work.run_n = std::clamp(s_.work.run_n, 1, 10000);
  ImGui::SameLine();
  ImGui::TextUnformatted("steps");

  ImGui::BeginDisabled(busy);
  ImGui::BeginDisabled((s_.doc.undo_depth() == 0));
  if (ImGui::Button("Undo")) undo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  ImGui::BeginDisabled((s_.doc.redo_depth() == 0));
  if (ImGui::Button("Redo")) redo();
  ImGui::EndDisabled();
  ImGui::SameLine();
  if (ImGui::Button("Reset")) reset_to_loaded();
  tooltip("Back to the mesh as loaded (undoable)");
  ImGui::EndDisabled();
  ImGui::SameLine();
  const std::size_t bytes = s_.doc.history_bytes();
  const std::size_t dropped = s_.doc.history_dropped();
  if (dropped > 0) ImGui::TextDisabled("%zu/%zu, %zu dropped", s_.doc.undo_depth(), s_.doc.budget().max_entries, dropped);
  else ImGui::TextDisabled("%zu/%zu", s_.doc.undo_depth(), s_.doc.budget().max_entries);
  if (ImGui::IsItemHovered())
    ImGui::SetTooltip("Undo history: %zu steps back, %zu forward, %.1f MB (packed losslessly). Bounded to the last %zu "
                      "steps and %zu MB per pane, undo and redo together; %zu older entries were dropped to stay "
                      "within it%s (Reset still works).",
                      s_.doc.undo_depth(), s_.doc.redo_depth(), double(bytes) / (1 << 20),
                      s_.doc.budget().max_entries, s_.doc.budget().max_bytes >> 20, dropped,
                      dropped > 0 && s_.doc.undo_depth() == 0 ? ": one step of this mesh is larger than the budget" : "");
  // The step's progress row is always there; idle, it is empty and Stop is off.
  const bool stepping = busy && s_.work.job->kind() == Job::Kind::Step;
  ImGui::ProgressBar(stepping ? s_.work.job->progress() : 0.f, ImVec2(-60 * content_scale_, 0),
                     stepping ? nullptr : "");
  ImGui::SameLine();
  ImGui::BeginDisabled(!busy && !s_.work.playing && s_.work.run_remaining == 0);
  if (ImGui::Button("Stop", ImVec2(-1, 0))) stop_work();
  ImGui::EndDisabled();
  tooltip("Stop the running step, Play or Run (Esc)");

  const double e = s_.doc.edge_unit();
  if (s_.doc.last_stats()) {
    const MethodStepStats& st = *s_.doc.last_stats();
    if (!s_.doc.steps().empty() && s_.doc.steps().back().is("bilateral"))
      ImGui::TextDisabled("last: %zu moved, %zu fixed, %.1f neighbours", st.vertices_moved, st.vertices_fixed,
                          st.mean_neighbours);
    else
      ImGui::TextDisabled("last: %zu moved, %zu fixed (%s)", st.vertices_moved, st.vertices_fixed,
                          s_.doc.steps().empty() ? "" : method_cli_name(s_.doc.steps().back()).c_str());
    ImGui::TextDisabled("moved mean %.3g e, max %.3g e", st.mean_displacement / e, st.max_displacement / e);
    if (s_.doc.last_step_too_large()) {
      ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.f, 0.7f, 0.3f, 1.f));
      ImGui::TextUnformatted("! a vertex moved more than ρ/2: σs too large?");
      ImGui::PopStyleColor();
      tooltip("The largest displacement of the last step exceeds half the neighbourhood radius: vertices are "
              "crossing features rather than settling on the surface. Try a smaller σs (a pick on a flatter "
              "region) or undo.");
    } else if (st.volume_scale != 1) {
      ImGui::TextDisabled("volume scale %.6f", st.volume_scale);
    } else {
      ImGui::TextDisabled(" ");
    }
  } else {
    ImGui::TextDisabled("last: —");
    ImGui::TextDisabled(" ");
    ImGui::TextDisabled(" ");
  }
}

// The numbers and curves that say whether a choice is good.
void Viewer::ui_judge_tab() {
  const bool busy = s_.work.job != nullptr;
  ImGui::TextUnformatted("reference:");
  ImGui::SameLine();
  if (s_.judge.evaluator) ImGui::TextUnformatted(s_.judge.reference_path.filename().string().c_str());
  else ImGui::TextDisabled("none");
  ImGui::BeginDisabled(busy || !s_.doc.has_mesh());
  if (ImGui::SmallButton("Load reference...")) {
    s_.judge.reference_dialog = true;
    s_.dialog.popup_to_open = "Open mesh";
  }
  ImGui::EndDisabled();
  tooltip("A clean mesh to measure against: the same connectivity gives θ, Ev and vertex distances; "
          "another (a scan against its CAD model) gives surface distances. Also --reference CLEAN.");
  ImGui::SameLine();
  ImGui::BeginDisabled(!s_.judge.evaluator || busy);
  if (ImGui::SmallButton("Clear")) {
    s_.judge.evaluator.reset();
    s_.judge.notes.clear();
    s_.doc.clear_judgements();
  }
  ImGui::EndDisabled();
  for (const auto& n : s_.judge.notes) ImGui::TextWrapped("%s", n.c_str());
  if (ImGui::Checkbox("count self-intersections", &s_.judge.self_intersections)) s_.doc.clear_judgements();
  tooltip("After every step: triangle pairs that cross (touching neighbours do not count). The paper's failure "
          "mode: both sides of a sharp edge moving inwards until they cross.");
  ImGui::TextDisabled(s_.pick.centre ? "probe: σs re-measured at the pick" : "probe: pick a point to measure noise");
  ImGui::Separator();

  // Both panes at a glance ("which is better here"), then the active one in full.
  if (s_.judge.evaluator) {
    auto theta_of = [&](PaneId p) {
      const auto r = s_.doc.records(p);
      return (!r.empty() && r.back().iteration == s_.doc.iteration(p)) ? r.back().theta_deg : std::nan("");
    };
    const double ta = theta_of(PaneId::A), tb = theta_of(PaneId::B);
    ImGui::Text("θ  A: %s   B: %s", std::isnan(ta) ? "—" : (std::to_string(ta).substr(0, 6) + "°").c_str(),
                std::isnan(tb) ? "—" : (std::to_string(tb).substr(0, 6) + "°").c_str());
  }
  const PaneId sl = s_.doc.active();
  const auto recs = s_.doc.records(sl);
  const IterationRecord* cur = (!recs.empty() && recs.back().iteration == s_.doc.iteration()) ? &recs.back() : nullptr;
  ImGui::Text("pane %s, iteration %d%s", sl == PaneId::A ? "A" : "B", s_.doc.iteration(),
              cur ? "" : (busy ? "  (judging...)" : "  (not judged)"));
  auto row = [&](const char* name, double v, const char* fmt_unit) {
    ImGui::TextUnformatted(name);
    ImGui::SameLine(150 * content_scale_);
    if (std::isnan(v)) ImGui::TextDisabled("—");
    else ImGui::Text(fmt_unit, v);
  };
  const double nan = std::nan("");
  const double e = s_.doc.edge_unit();
  row("θ normal error", cur ? cur->theta_deg : nan, "%.3f°");
  // The painted region and the rest apart (Denoise ▸ Region).
  const auto [theta_in, theta_out] = s_.doc.region_theta(sl);
  row("θ in the region", theta_in, "%.3f°");
  row("θ outside it", theta_out, "%.3f°");
  row("Ev", cur ? cur->ev : nan, "%.4g");
  row(s_.judge.evaluator && !s_.judge.notes.empty() ? "surface mean" : "mean vertex dist.", cur ? cur->mean_vertex_distance : nan, "%.4g");
  row("Hausdorff", cur ? cur->hausdorff : nan, "%.4g");
  row("volume ratio", cur ? cur->volume_ratio : nan, "%.5f");
  row("probe σs", cur ? cur->probe_sigma : nan, "%.4g");
  row("probe σs / edge", cur ? cur->probe_sigma / e : nan, "%.3f e");
  row("self-intersections", cur && cur->self_intersections >= 0 ? double(cur->self_intersections) : nan, "%.0f");
  row("noise level", s_.judge.estimator ? s_.judge.estimator->sigma() / e : nan, "%.3f e");
  row("estimate (no ref.)", cur ? cur->estimate / e : nan, "%.4f e");
  if (s_.doc.selected_count() > 0) {
    const auto [est_in, est_out] = s_.doc.region_estimate(sl, s_.judge.estimator.get());
    row("  in the region", est_in / e, "%.4f e");
    row("  outside it", est_out / e, "%.4f e");
  }

  // Curves over the iterations judged so far, the best θ marked.
  auto plot = [&](const char* label, auto value) {
    std::vector<float> ys;
    for (const auto& r : recs) {
      double v = value(r);
      if (!std::isnan(v)) ys.push_back(float(v));
    }
    if (ys.size() < 2) {
      ImGui::TextDisabled("%s: needs two judged iterations", label);
      return;
    }
    auto [lo, hi] = std::minmax_element(ys.begin(), ys.end());
    char overlay[96];
    std::snprintf(overlay, sizeof overlay, "%s  %.3g .. %.3g", label, double(*lo), double(*hi));
    ImGui::PlotLines("##plot", ys.data(), int(ys.size()), 0, overlay, *lo, *hi,
                     ImVec2(ImGui::GetContentRegionAvail().x, 52 * content_scale_));
  };
  ImGui::PushID("theta");
  if (s_.judge.evaluator && s_.judge.notes.empty()) plot("θ", [](const IterationRecord& r) { return r.theta_deg; });
  else if (s_.judge.evaluator) plot("Hausdorff", [](const IterationRecord& r) { return r.hausdorff; });
  ImGui::PopID();
  ImGui::PushID("probe");
  if (s_.pick.centre) plot("probe σs", [](const IterationRecord& r) { return r.probe_sigma; });
  ImGui::PopID();
  ImGui::PushID("estimate");
  if (s_.judge.estimator) plot("estimate", [](const IterationRecord& r) { return r.estimate; });
  ImGui::PopID();
  ImGui::PushID("si");
  if (s_.judge.self_intersections)
    plot("self-intersections", [](const IterationRecord& r) { return double(r.self_intersections < 0 ? -1 : r.self_intersections); });
  ImGui::PopID();
  // The best state so far, pinned outside the undo budget (document.h).
  if (const auto& pin = s_.doc.pinned(s_.doc.active())) {
    if (pin->by_theta) ImGui::Text("best θ %.3f° at iteration %d", pin->score, pin->state.iteration);
    else ImGui::Text("best estimate %.4f e at iteration %d", pin->score / e, pin->state.iteration);
    ImGui::SameLine();
    ImGui::BeginDisabled(busy || pin->state.iteration == s_.doc.iteration());
    if (ImGui::SmallButton("Go to best")) {
      const int target = pin->state.iteration;
      if (go_to_iteration(target)) set_status("Iteration " + std::to_string(target) + ": the best so far (undoable)");
      else set_status("Iteration " + std::to_string(target) + " could not be restored", true);
    }
    ImGui::EndDisabled();
    tooltip("Kept outside the undo history: reachable after any number of steps");
  }
  ImGui::Separator();
  ImGui::TextUnformatted("Play and Run stop by themselves when:");
  ImGui::BeginDisabled(!s_.judge.evaluator);
  ImGui::Checkbox("θ passed its minimum", &s_.judge.stop_on_theta);
  ImGui::EndDisabled();
  ImGui::BeginDisabled(s_.judge.evaluator != nullptr || !s_.judge.estimator);
  ImGui::Checkbox("the estimate passed its minimum", &s_.judge.stop_on_estimate);
  ImGui::EndDisabled();
  tooltip("Without a reference: the reference-free error estimate rose for two steps; goes back to its lowest "
          "iteration (undoable)");
  ImGui::SetNextItemWidth(105 * content_scale_);
  if (ImGui::InputInt("Play's cap of steps", &s_.judge.play_cap, 10, 100)) s_.judge.play_cap = std::max(1, s_.judge.play_cap);
  tooltip("Play stops after this many steps whatever the rules above say");
  ImGui::BeginDisabled(!s_.judge.self_intersections);
  ImGui::Checkbox("self-intersections grow", &s_.judge.stop_on_self_intersections);
  ImGui::EndDisabled();
  tooltip("More crossing pairs than the fewest seen so far (a noisy scan may have some from the start)");
  ImGui::Checkbox("the probe stops falling", &s_.judge.stop_on_probe);
  ImGui::SameLine();
  ImGui::SetNextItemWidth(70 * content_scale_);
  float pct = s_.judge.probe_change * 100.f;
  if (ImGui::DragFloat("##probe_change", &pct, 0.1f, 0.1f, 50.f, "< %.1f %%")) s_.judge.probe_change = pct / 100.f;
  tooltip("The probe's σs fell by less than this fraction in the last step: the noise at the pick is gone.");
}

void Viewer::ui_view_section() {
  ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("View")) return;
  int shading = s_.view.flat_shading ? 1 : 0;
  ImGui::RadioButton("smooth", &shading, 0);
  ImGui::SameLine();
  ImGui::RadioButton("flat", &shading, 1);
  s_.view.flat_shading = shading == 1;
  ImGui::SameLine();
  ImGui::Checkbox("wireframe", &s_.view.wireframe);
  ImGui::Checkbox("split A | B", &s_.view.split);
  ImGui::SameLine();
  ImGui::Checkbox("link cameras", &s_.view.link_cameras);
  tooltip("Both panes seen from the same camera (off: each pane keeps its own view)");
  int ov = int(s_.view.overlay);
  ImGui::SetNextItemWidth(-110 * content_scale_);
  if (ImGui::Combo("overlay", &ov, "mean curvature H\0normal error (°)\0displacement (mean edges)\0self-intersections\0vertex colours (file)\0texture (file)\0")) {
    s_.view.overlay = OverlayKind(ov);
    if (!s_.view.overlay_before && !s_.view.overlay_after) s_.view.overlay_after = true;
    recolor();
  }
  help_marker("Normal error: per face against the reference, viridis over a fixed range (needs a reference). "
              "Displacement: how far each vertex moved from the mesh as loaded. Self-intersections: faces in "
              "crossing pairs, yellow. Vertex colours: the colours the file carries (grey if it has none). "
              "Texture: the file's diffuse map drawn with its coordinates (a checker where no map is named, "
              "grey without coordinates; plain while the camera moves a large mesh or with the wireframe).");
  ImGui::TextUnformatted("show on:");
  ImGui::SameLine();
  ImGui::Checkbox("A", &s_.view.overlay_before);
  ImGui::SameLine();
  ImGui::Checkbox("B", &s_.view.overlay_after);
  tooltip("By default pane B shows the mean curvature; untick both for the plain shading (--overlay none)");
  if (s_.view.overlay == OverlayKind::NormalError) {
    ImGui::SetNextItemWidth(-110 * content_scale_);
    if (ImGui::SliderFloat("range °", &s_.view.error_range_deg, 1.f, 90.f, "0 .. %.0f°")) recolor();
  }
  if (s_.view.overlay == OverlayKind::SelfIntersections) {
    if (ImGui::Button("Show next crossing")) show_next_crossing();
    remember_widget("next_crossing");
    tooltip("Frames the next face of a crossing pair, a few mean edges wide, on the pane the overlay shows");
  }
  if (s_.view.overlay == OverlayKind::Displacement) {
    ImGui::SetNextItemWidth(-110 * content_scale_);
    if (ImGui::SliderFloat("range e", &s_.view.displacement_range_edges, 0.05f, 10.f, "0 .. %.2f e")) recolor();
  }
  ImGui::PushItemWidth(-110 * content_scale_);
  if (ImGui::SliderFloat("percentile", &s_.view.curvature_percentile, 50.f, 100.f, "%.1f %%"))
    refit_curvature_range();
  help_marker("The colour range is ± this percentile of |H| over the mesh as loaded, and stays fixed "
              "across iterations so colours compare between steps.");
  float lo = s_.view.curvature_range * 0.01f, hi = s_.view.curvature_range * 100.f;
  if (ImGui::DragFloat("range |H|", &s_.view.curvature_range, s_.view.curvature_range * 0.01f, lo, hi, "%.4g",
                       ImGuiSliderFlags_Logarithmic))
    recolor();
  ImGui::PopItemWidth();
  if (ImGui::SmallButton("Re-fit to current")) {
    float r = abs_percentile(s_.doc.after().curvature, s_.view.curvature_percentile);
    if (r > 0) s_.view.curvature_range = r;
    recolor();
  }
  tooltip("Fit the range to the current iteration's curvature (same percentile)");
  ImGui::TextDisabled("back faces: olive (folds, open insides)");
  ImGui::PushStyleColor(ImGuiCol_Text, ImVec4(1.f, 0.8f, 0.3f, 1.f));
  if (s_.doc.has_mesh() && s_.doc.oriented_volume0() < 0)
    ImGui::TextWrapped("faces wound inward: from outside, back faces");
  // Neighbours wound against each other cannot share an edge in a half-edge
  // mesh: the loader keeps such faces on split vertices, where the
  // orientation flips from one face to the next.
  if (const std::size_t f = s_.doc.has_mesh() ? s_.doc.report().faces_on_split_vertices : 0)
    ImGui::TextWrapped("%zu faces on split vertices: winding inconsistent or non-manifold there", f);
  ImGui::PopStyleColor();
  if (ImGui::Button(s_.doc.flipped() ? "Flip orientation (flipped)" : "Flip orientation")) flip_orientation();
  remember_widget("flip_orientation");
  tooltip("Every face counts as wound the other way round: front faces, the sign of the mean curvature and "
          "the faces written on save follow (bmd denoise --flip-orientation). Undoable.");
}

void Viewer::ui_screenshot_section() {
  ImGui::SetNextItemOpen(true, ImGuiCond_Once);
  if (!ImGui::CollapsingHeader("Screenshot")) return;
  ImGui::PushItemWidth(-110 * content_scale_);
  ImGui::Combo("size", &s_.shot.size_mode, "window\0""2× window\0""3840×""2160\0custom\0");
  ImGui::BeginDisabled(s_.shot.size_mode != 3);
  ImGui::InputInt("width", &s_.shot.w, 16, 256);
  ImGui::InputInt("height", &s_.shot.h, 16, 256);
  ImGui::EndDisabled();
  s_.shot.w = std::clamp(s_.shot.w, 16, 16384);
  s_.shot.h = std::clamp(s_.shot.h, 16, 16384);
  ImGui::PopItemWidth();
  ImGui::Checkbox("include UI", &s_.shot.with_ui);
  ImGui::SameLine();
  ImGui::Checkbox("transparent", &s_.shot.transparent);
  ImGui::Checkbox("caption with the parameters", &s_.shot.caption);
  if (ImGui::Button("Save PNG (F12)", ImVec2(-1, 0))) s_.shot.requested = true;
  ImGui::TextWrapped("last: %s", s_.shot.last.empty() ? "—" : s_.shot.last.c_str());
}

}  // namespace bmd::viewer
