#include "core/eval/iteration_record.h"

#include "core/errors.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace bmd {
namespace {

// Okabe-Ito: distinguishable with the common colour-vision deficiencies.
constexpr const char* kColours[] = {"#0072B2", "#D55E00", "#009E73", "#CC79A7", "#E69F00", "#56B4E9", "#000000", "#F0E442"};

std::string f2(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.2f", x);
  return buf;
}
std::string label(double x) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.4g", x);
  return buf;
}
std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    if (c == '<') out += "&lt;";
    else if (c == '>') out += "&gt;";
    else if (c == '&') out += "&amp;";
    else if (c == '"') out += "&quot;";
    else out += c;
  }
  return out;
}

// Round tick spacing (1, 2 or 5 times a power of ten) giving about `n` ticks.
double tick_step(double span, int n) {
  double raw = span / n, p = std::pow(10.0, std::floor(std::log10(raw)));
  for (double m : {1.0, 2.0, 5.0, 10.0})
    if (m * p >= raw) return m * p;
  return 10 * p;
}

}  // namespace

std::string records_svg(std::span<const RecordSeries> series, const PlotOptions& o) {
  for (const auto& m : o.metrics) (void)record_value(IterationRecord{}, m);  // unknown names throw here
  int max_it = 1;
  for (const auto& s : series)
    for (const auto& r : s.records) max_it = std::max(max_it, r.iteration);

  struct Panel {
    std::string metric;
    double lo, hi;
  };
  std::vector<Panel> panels;
  for (const auto& m : o.metrics) {
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& s : series)
      for (const auto& r : s.records) {
        double v = record_value(r, m);
        if (std::isfinite(v)) lo = std::min(lo, v), hi = std::max(hi, v);
      }
    if (lo > hi) continue;  // nothing measured: no panel
    if (hi - lo < 1e-12 * std::max(1.0, std::abs(hi))) {
      double d = std::max(std::abs(hi) * 0.05, 1e-9);
      lo -= d, hi += d;
    }
    panels.push_back({m, lo, hi});
  }

  const int legend_n = std::min<int>(o.max_legend_entries, static_cast<int>(series.size()));
  const bool legend = legend_n > 1 || (legend_n == 1 && !series[0].label.empty());
  const double left = 70, right = legend ? 170 : 20, top_pad = 28, bottom_pad = 38;
  const double title_h = o.title.empty() ? 0 : 24;
  const double W = o.width, PH = o.panel_height;
  const double H = title_h + std::max<std::size_t>(panels.size(), 1) * PH;
  std::string svg = "<svg xmlns=\"http://www.w3.org/2000/svg\" width=\"" + f2(W) + "\" height=\"" + f2(H) +
                    "\" viewBox=\"0 0 " + f2(W) + " " + f2(H) + "\" font-family=\"sans-serif\" font-size=\"11\">\n";
  svg += "<rect width=\"100%\" height=\"100%\" fill=\"white\"/>\n";
  if (!o.title.empty())
    svg += "<text x=\"" + f2(W / 2) + "\" y=\"17\" text-anchor=\"middle\" font-size=\"14\">" + escape(o.title) + "</text>\n";
  if (panels.empty())
    svg += "<text x=\"" + f2(W / 2) + "\" y=\"" + f2(title_h + PH / 2) +
           "\" text-anchor=\"middle\">no metric was computed</text>\n";

  for (std::size_t pi = 0; pi < panels.size(); ++pi) {
    const Panel& p = panels[pi];
    const double y0 = title_h + pi * PH + top_pad, y1 = title_h + (pi + 1) * PH - bottom_pad;
    const double x0 = left, x1 = W - right;
    auto X = [&](double it) { return x0 + (x1 - x0) * it / max_it; };
    auto Y = [&](double v) { return y1 - (y1 - y0) * (v - p.lo) / (p.hi - p.lo); };
    svg += "<g>\n<text x=\"" + f2(x0) + "\" y=\"" + f2(y0 - 10) + "\" font-weight=\"bold\">" + escape(p.metric) + "</text>\n";
    // Axes with ticks and grid lines.
    svg += "<line x1=\"" + f2(x0) + "\" y1=\"" + f2(y1) + "\" x2=\"" + f2(x1) + "\" y2=\"" + f2(y1) + "\" stroke=\"black\"/>\n";
    svg += "<line x1=\"" + f2(x0) + "\" y1=\"" + f2(y0) + "\" x2=\"" + f2(x0) + "\" y2=\"" + f2(y1) + "\" stroke=\"black\"/>\n";
    const double xs = std::max(1.0, tick_step(max_it, 10));
    for (double it = 0; it <= max_it + 1e-9; it += xs) {
      svg += "<line x1=\"" + f2(X(it)) + "\" y1=\"" + f2(y1) + "\" x2=\"" + f2(X(it)) + "\" y2=\"" + f2(y1 + 4) + "\" stroke=\"black\"/>";
      svg += "<text x=\"" + f2(X(it)) + "\" y=\"" + f2(y1 + 15) + "\" text-anchor=\"middle\">" + label(it) + "</text>\n";
    }
    svg += "<text x=\"" + f2((x0 + x1) / 2) + "\" y=\"" + f2(y1 + 30) + "\" text-anchor=\"middle\">iteration</text>\n";
    const double ys = tick_step(p.hi - p.lo, 5);
    for (double v = std::ceil(p.lo / ys) * ys; v <= p.hi + ys * 1e-9; v += ys) {
      svg += "<line x1=\"" + f2(x0) + "\" y1=\"" + f2(Y(v)) + "\" x2=\"" + f2(x1) + "\" y2=\"" + f2(Y(v)) + "\" stroke=\"#ddd\"/>";
      svg += "<text x=\"" + f2(x0 - 5) + "\" y=\"" + f2(Y(v) + 4) + "\" text-anchor=\"end\">" + label(std::abs(v) < ys * 1e-9 ? 0 : v) + "</text>\n";
    }
    // One polyline per run of finite values: a value not computed is a gap.
    for (std::size_t si = 0; si < series.size(); ++si) {
      const char* colour = kColours[si % std::size(kColours)];
      std::string pts;
      auto flush = [&] {
        if (pts.empty()) return;
        svg += "<polyline fill=\"none\" stroke=\"" + std::string(colour) + "\" stroke-width=\"1.5\" points=\"" + pts + "\"/>\n";
        pts.clear();
      };
      for (const auto& r : series[si].records) {
        double v = record_value(r, p.metric);
        if (!std::isfinite(v)) {
          flush();
          continue;
        }
        if (!pts.empty()) pts += ' ';
        pts += f2(X(r.iteration));
        pts += ',';
        pts += f2(Y(v));
      }
      flush();
    }
    // The best iteration: a dashed line, and a ring on the best series' value.
    if (o.best_iteration >= 0) {
      const double bx = X(o.best_iteration);
      svg += "<line x1=\"" + f2(bx) + "\" y1=\"" + f2(y0) + "\" x2=\"" + f2(bx) + "\" y2=\"" + f2(y1) +
             "\" stroke=\"#444\" stroke-dasharray=\"4 3\"/>\n";
      svg += "<text x=\"" + f2(bx + 3) + "\" y=\"" + f2(y0 + 10) + "\" fill=\"#444\">best: " + std::to_string(o.best_iteration) + "</text>\n";
      if (o.best_series >= 0 && static_cast<std::size_t>(o.best_series) < series.size())
        for (const auto& r : series[o.best_series].records) {
          double v = record_value(r, p.metric);
          if (r.iteration == o.best_iteration && std::isfinite(v))
            svg += "<circle cx=\"" + f2(bx) + "\" cy=\"" + f2(Y(v)) + "\" r=\"4\" fill=\"none\" stroke=\"black\" stroke-width=\"1.5\"/>\n";
        }
    }
    if (legend) {
      for (int si = 0; si < legend_n; ++si) {
        const double ly = y0 + 14 * si + 6;
        const std::string name = series[si].label.empty() ? "run" : series[si].label;
        svg += "<line x1=\"" + f2(x1 + 10) + "\" y1=\"" + f2(ly) + "\" x2=\"" + f2(x1 + 28) + "\" y2=\"" + f2(ly) +
               "\" stroke=\"" + kColours[si % std::size(kColours)] + "\" stroke-width=\"2\"/>";
        svg += "<text x=\"" + f2(x1 + 32) + "\" y=\"" + f2(ly + 4) + "\">" + escape(name) + "</text>\n";
      }
      if (static_cast<int>(series.size()) > legend_n)
        svg += "<text x=\"" + f2(x1 + 10) + "\" y=\"" + f2(y0 + 14 * legend_n + 10) + "\">+" +
               std::to_string(series.size() - legend_n) + " more</text>\n";
    }
    svg += "</g>\n";
  }
  svg += "</svg>\n";
  return svg;
}

}  // namespace bmd
