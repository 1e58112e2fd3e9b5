// Annotations over the 3D views: split-view labels, the curvature colour
// bar and the live pick readout, drawn with ImGui's font into the window or a
// screenshot framebuffer alike.
#include "viewer.h"

#include "colormap.h"

#include <imgui.h>
#include <backends/imgui_impl_opengl3.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

namespace bmd::viewer {

// View labels and the colour bar: drawn with ImGui's font into any target
// (window or screenshot FBO) through stand-alone draw lists. Each view gets its
// own list in view-local coordinates, placed by DisplayPos, so both halves of
// a split view rasterise their text at the same pixel phase.
namespace {
void render_draw_list(ImDrawList& dl, int w, int h, float scale, ImVec2 origin_px) {
  ImDrawList* lists[] = {&dl};
  ImDrawData dd;
  dd.Valid = true;
  dd.CmdLists = lists;
  dd.CmdListsCount = 1;
  dd.TotalVtxCount = dl.VtxBuffer.Size;
  dd.TotalIdxCount = dl.IdxBuffer.Size;
  dd.DisplayPos = ImVec2(-origin_px.x / scale, -origin_px.y / scale);
  dd.DisplaySize = ImVec2(float(w) / scale, float(h) / scale);
  dd.FramebufferScale = ImVec2(scale, scale);
  ImGui_ImplOpenGL3_RenderDrawData(&dd);
}
}  // namespace

void Viewer::draw_annotations(int w, int h, const Rect& area_fb, float scale) {
  if (!s_.doc.has_mesh()) return;
  auto rects = view_rects(area_fb);
  for (std::size_t i = 0; i < rects.size(); ++i) {
    ImDrawList dl(ImGui::GetDrawListSharedData());
    dl._ResetForNewFrame();
    Rect local{0, 0, std::floor(rects[i].w / scale), std::floor(rects[i].h / scale)};
    dl.PushClipRect(ImVec2(0, 0), ImVec2(local.w, local.h));
    dl.PushTextureID(ImGui::GetIO().Fonts->TexID);
    build_annotations(dl, local, int(i));
    render_draw_list(dl, w, h, scale, ImVec2(rects[i].x, rects[i].y));
  }
  if (s_.pick.dragging && s_.pick.centre && s_.pick.end && !scripted_) {
    // Live readout beside the cursor while picking (window only).
    ImDrawList dl(ImGui::GetDrawListSharedData());
    dl._ResetForNewFrame();
    dl.PushClipRect(ImVec2(0, 0), ImVec2(float(w) / scale, float(h) / scale));
    dl.PushTextureID(ImGui::GetIO().Fonts->TexID);
    ImFont* font = label_font_ ? label_font_ : ImGui::GetFont();
    char buf[128];
    glm::vec2 c = s_.view.camera.project(*s_.pick.end, s_.input.drag_rect) / scale;
    if (s_.pick.estimate)
      std::snprintf(buf, sizeof buf, "σc = %.4g   σs = %.4g   (%zu vertices)", s_.pick.radius,
                    s_.pick.estimate->sigma_s, s_.pick.estimate->neighbours);
    else
      std::snprintf(buf, sizeof buf, "σc = %.4g", s_.pick.radius);
    ImVec2 p(c.x + 14, c.y + 10);
    ImVec2 ts = font->CalcTextSizeA(15.f, 1e9f, 0, buf);
    dl.AddRectFilled(ImVec2(p.x - 5, p.y - 3), ImVec2(p.x + ts.x + 5, p.y + ts.y + 3), IM_COL32(15, 16, 18, 210), 4);
    dl.AddText(font, 15.f, p, IM_COL32(255, 220, 120, 255), buf);
    render_draw_list(dl, w, h, scale, ImVec2(0, 0));
  }
}

void Viewer::build_annotations(ImDrawList& dl, const Rect& r, int view_index) {
  ImFont* font = label_font_ ? label_font_ : ImGui::GetFont();
  const float fs = 17.f;  // logical px
  const float pad = 8.f;
  char buf[128];
  const bool before = s_.view.split && view_index == 0;
  if (s_.view.split) {
    if (before) std::snprintf(buf, sizeof buf, "before  ·  as loaded");
    else std::snprintf(buf, sizeof buf, "after  ·  iteration %d", s_.doc.iteration());
    ImVec2 ts = font->CalcTextSizeA(fs, 1e9f, 0, buf);
    ImVec2 p(std::floor(r.x + (r.w - ts.x) / 2), r.y + 12);
    dl.AddRectFilled(ImVec2(p.x - pad, p.y - pad / 2), ImVec2(p.x + ts.x + pad, p.y + ts.y + pad / 2),
                     IM_COL32(15, 16, 18, 190), 6.f);
    dl.AddText(font, fs, p, before ? IM_COL32(200, 205, 215, 255) : IM_COL32(255, 255, 255, 255), buf);
  }
  const bool overlay = before ? s_.view.overlay_before : s_.view.overlay_after;
  if (!overlay) return;
  // Colour bar legend at the lower right of this view.
  const float bar_w = 12, bar_h = std::floor(std::min(150.f, r.h * 0.3f));
  const float fs_small = 14.f;
  float x1 = r.x + r.w - 18, x0 = x1 - bar_w;
  float y0 = r.y + r.h - bar_h - 24, y1 = y0 + bar_h;
  const char* title = "mean curvature H";
  ImVec2 tts = font->CalcTextSizeA(fs_small, 1e9f, 0, title);
  float label_w = font->CalcTextSizeA(fs_small, 1e9f, 0, "+0.000").x;
  float box_x0 = std::min(x0 - label_w - 14, x1 - tts.x - 4);
  dl.AddRectFilled(ImVec2(box_x0 - 6, y0 - tts.y - 16), ImVec2(x1 + 8, y1 + 10), IM_COL32(15, 16, 18, 170), 6.f);
  dl.AddText(font, fs_small, ImVec2(x1 - tts.x, y0 - tts.y - 10), IM_COL32(230, 230, 230, 255), title);
  const int segs = 24;
  auto col = [](const float* c) { return IM_COL32(int(c[0] * 255), int(c[1] * 255), int(c[2] * 255), 255); };
  for (int k = 0; k < segs; ++k) {
    float c0[3], c1[3];
    diverging_color(1.f - 2.f * float(k) / segs, c0);
    diverging_color(1.f - 2.f * float(k + 1) / segs, c1);
    float ya = y0 + bar_h * float(k) / segs, yb = y0 + bar_h * float(k + 1) / segs;
    dl.AddRectFilledMultiColor(ImVec2(x0, ya), ImVec2(x1, yb), col(c0), col(c0), col(c1), col(c1));
  }
  dl.AddRect(ImVec2(x0, y0), ImVec2(x1, y1), IM_COL32(0, 0, 0, 200));
  const float R = s_.view.curvature_range;
  const float ticks[3] = {R, 0.f, -R};
  for (int k = 0; k < 3; ++k) {
    float y = std::floor(y0 + bar_h * float(k) / 2.f);
    if (k == 1) std::snprintf(buf, sizeof buf, "0");
    else std::snprintf(buf, sizeof buf, "%+.3g", double(ticks[k]));
    ImVec2 ts = font->CalcTextSizeA(fs_small, 1e9f, 0, buf);
    dl.AddLine(ImVec2(x0 - 4, y), ImVec2(x0, y), IM_COL32(230, 230, 230, 255));
    dl.AddText(font, fs_small, ImVec2(x0 - 7 - ts.x, y - ts.y / 2), IM_COL32(230, 230, 230, 255), buf);
  }
}

}  // namespace bmd::viewer
