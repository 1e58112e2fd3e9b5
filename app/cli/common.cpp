#include "common.h"

#include "core/errors.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <limits>
#include <iostream>
#include <thread>

namespace fs = std::filesystem;

namespace bmd::cli {

std::string fmt(double x, int digits) {
  char buf[64];
  std::snprintf(buf, sizeof buf, "%.*g", digits, x);
  return buf;
}

namespace {

// The three numbers of "X,Y,Z", or false.
bool split_point(const std::string& s, Vec3& out) {
  const char* c = s.c_str();
  for (int k = 0; k < 3; ++k) {
    char* end = nullptr;
    out[k] = std::strtod(c, &end);
    if (end == c || !std::isfinite(out[k])) return false;
    c = end;
    if (k < 2) {
      if (*c != ',') return false;
      ++c;
    }
  }
  return *c == '\0';
}

}  // namespace

CLI::Validator point_triple() {
  return CLI::Validator(
      [](std::string& s) -> std::string {
        Vec3 p;
        if (!split_point(s, p)) return "must be X,Y,Z: three finite numbers separated by commas (got '" + s + "')";
        return {};
      },
      "X,Y,Z");
}

Vec3 parse_point(const std::string& text) {
  Vec3 p(0, 0, 0);
  if (!split_point(text, p)) throw InvalidArgument("not a point X,Y,Z: '" + text + "'");
  return p;
}

std::vector<std::string> made_by(const std::string& command, const std::string& in) {
  return {"made by bmd " BMD_VERSION " (bmd " + command + ")", "input: " + fs::path(in).filename().string()};
}


Progress::Progress(std::string l) : label(std::move(l)), tty(isatty(STDERR_FILENO)) {}

bool Progress::operator()(float f) {
  if (!tty) return true;
  int pct = static_cast<int>(f * 100);
  if (pct != last) {
    last = pct;
    std::fprintf(stderr, "\r%s %3d%%", label.c_str(), pct);
    std::fflush(stderr);
  }
  return true;
}

void Progress::done() {
  if (tty && last >= 0) std::fprintf(stderr, "\r\033[K");
  last = -1;
}

Mesh load(const std::string& path, LoadReport* report, FileAttributes* attrs) {
  Progress p("loading " + path);
  LoadOptions opt;
  opt.progress = std::ref(p);
  opt.attributes = attrs;
  LoadReport local;
  Mesh m = load_mesh(path, report ? report : &local, opt);
  p.done();
  const LoadReport& r = report ? *report : local;
  if (r.faces_on_split_vertices)
    std::cerr << path << ": " << r.faces_on_split_vertices << " non-manifold faces kept on "
              << r.vertices_added_by_split << " split vertices\n";
  return m;
}

void require_surface(const Mesh& mesh, const std::string& path) {
  if (mesh.n_faces() == 0)
    throw IoError(path, "the file has no faces (a point cloud?): the filter needs a surface");
}

void warn_if_shrunk(double ratio) {
  if (std::isfinite(ratio) && ratio < kVolumeWarning)
    std::cerr << "warning: the volume fell to " << fmt(ratio) << " of the input's (below " << fmt(kVolumeWarning)
              << "): the mesh has shrunk; fewer iterations or volume preservation keep it\n";
}

void check_output(const std::string& out, bool overwrite) {
  mesh_format_of(out);  // throws for an unknown extension
  // Refused here, before the work, as the save would refuse it after.
  std::error_code ec;
  if (fs::is_symlink(fs::symlink_status(out, ec)) && !fs::exists(out, ec))
    throw IoError(out, "is a symbolic link to a missing file (not written through)");
  if (!overwrite && fs::exists(out)) throw IoError(out, "file exists (use --overwrite to replace it)");
}

// (a file created after check_output, while the run was busy)
void with_overwrite_hint(const std::function<void()>& save) {
  try {
    save();
  } catch (const IoError& e) {
    if (e.reason() != "file exists") throw;
    throw IoError(e.path(), e.reason() + " (use --overwrite to replace it)");
  }
}

void save(const Mesh& mesh, const std::string& out, const SaveOptions& so) {
  SaveReport r;
  with_overwrite_hint([&] { r = save_mesh(mesh, out, so); });
  for (const auto& n : r.notes) std::cerr << "note: " << out << ": " << n << "\n";
}

std::string ModelScale::volume(double work) const {
  const double v = std::ldexp(work, 3 * exp2);
  if (exp2 == 0 || work == 0 || !std::isfinite(work) || std::fpclassify(v) == FP_NORMAL) return fmt(v);
  // |work| 2^(3 exp2) = m 10^d with m in [1, 10), to fmt's 6 digits.
  const double l = std::log10(std::abs(work)) + 3.0 * exp2 * std::log10(2.0);
  double d = std::floor(l), m = std::pow(10.0, l - d);
  if (m >= 9.999995) m /= 10, d += 1;
  char buf[64];
  std::snprintf(buf, sizeof buf, "%s%.6ge%+03d", work < 0 ? "-" : "", m, static_cast<int>(d));
  return buf;
}

namespace {

// x scaled by 2^-e and back: x itself unless the work frame loses its bits.
double round_trip(double x, int e) { return std::ldexp(std::ldexp(x, -e), e); }

// Applies 2^e to every vertex on a face.
void scale_surface(Mesh& mesh, int e) {
  for (auto v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    Vec3& x = mesh.point(v);
    for (int k = 0; k < 3; ++k) x[k] = std::ldexp(x[k], e);
  }
}

}  // namespace

ModelScale to_work_frame(Mesh& mesh) {
  ModelScale s;
  for (auto v : mesh.vertices())
    if (!mesh.is_isolated(v))
      for (int k = 0; k < 3; ++k) s.largest = std::max(s.largest, std::abs(mesh.point(v)[k]));
  if (!(s.largest > 0) || !std::isfinite(s.largest)) return s;
  const int e = std::ilogb(s.largest);  // largest in [2^e, 2^(e+1))
  if (e >= -64 && e < 64) return s;
  s.exp2 = e + 1;
  bool exact = true;
  for (auto v : mesh.vertices())
    for (int k = 0; k < 3 && exact && !mesh.is_isolated(v); ++k) {
      const double x = mesh.point(v)[k];
      exact = round_trip(x, s.exp2) == x;
    }
  if (!exact) s.original = positions(mesh);
  scale_surface(mesh, -s.exp2);
  return s;
}

void to_model_frame(Mesh& mesh, const ModelScale& scale) {
  if (scale.exp2 == 0) return;
  scale_surface(mesh, scale.exp2);
  if (scale.original.empty()) return;
  // A vertex whose work-frame position is its input's, scaled, did not
  // move: it gets its input's bits back (the round trip lost some).
  for (auto v : mesh.vertices()) {
    if (mesh.is_isolated(v)) continue;
    const Vec3& o = scale.original[std::size_t(v.idx())];
    const Vec3& x = mesh.point(v);
    bool unmoved = true;
    for (int k = 0; k < 3; ++k) unmoved = unmoved && round_trip(o[k], scale.exp2) == x[k];
    if (unmoved) mesh.set_point(v, o);
  }
}

std::string frame_note(const ModelScale& scale) {
  if (scale.exp2 == 0) return {};
  const std::string how =
      scale.original.empty()
          ? " (exact)"
          : " (coordinates below " + fmt(std::ldexp(std::numeric_limits<double>::min(), scale.exp2)) +
                " lose bits in that frame where their vertices move; unmoved vertices keep theirs)";
  return "frame: coordinates up to " + fmt(scale.largest) + ", computed scaled by 2^" + std::to_string(-scale.exp2) +
         how + "; all figures in model units\n";
}

void refuse_scaled_evaluation(const std::string& path, const ModelScale& scale) {
  if (scale.exp2 != 0)
    throw InvalidArgument(path + ": --reference, --report and --stop-when need coordinates within 2^-64..2^64 "
                                 "in magnitude (this mesh is computed in a scaled frame)");
}

void check_estimate(const EstimatedParams& e, const std::string& centre, bool is_vertex, bool sigma_s_used,
                    const ModelScale& scale) {
  const std::string within = "within radius " + fmt(scale.to_model(e.sigma_c)) + " of " + centre;
  if (e.neighbours < 2) {
    if (is_vertex)
      throw InvalidArgument("no vertex but the centre lies " + within + ": its nearest neighbour lies " +
                            fmt(scale.to_model(e.radius_for_two)) + " away, so the radius must exceed that");
    throw InvalidArgument("fewer than two vertices lie " + within + ": the radius must exceed " +
                          fmt(scale.to_model(e.radius_for_two)) + " to reach two");
  }
  if (sigma_s_used && !(e.sigma_s > 0))
    throw InvalidArgument("the " + std::to_string(e.neighbours) + " vertices " + within +
                          " all lie in its tangent plane, so sigma_s would be 0: pick a noisy region or give --sigma-s");
  if (e.neighbours < kSteadyEstimate)
    std::cerr << "bmd: warning: the estimate rests on only " << e.neighbours << " vertices " << within
              << "; with fewer than " << kSteadyEstimate << ", sigma_s is unsteady: a larger radius steadies it\n";
}

PointPick estimate_at_point(const std::string& path, const Mesh& mesh, const Vec3& query, double radius,
                            bool sigma_s_used, const ModelScale& scale) {
  PointPick pick;
  const Vec3 q(scale.to_work(query[0]), scale.to_work(query[1]), scale.to_work(query[2]));
  pick.surface = closest_surface_point(mesh, q);
  if (pick.surface.face < 0) throw InvalidMesh(path + ": the mesh has no face, so no surface point to estimate at");
  pick.estimate = estimate_parameters(mesh, pick.surface.face, pick.surface.barycentric, radius);
  check_estimate(pick.estimate, "the surface point nearest " + fmt(query[0]) + "," + fmt(query[1]) + "," + fmt(query[2]),
                 false, sigma_s_used, scale);
  return pick;
}

std::string describe(const PointPick& pick, const ModelScale& scale) {
  const SurfacePoint& s = pick.surface;
  const Vec3& b = s.barycentric;
  return exact(scale.to_model(s.point[0])) + "," + exact(scale.to_model(s.point[1])) + "," +
         exact(scale.to_model(s.point[2])) + " on face " + std::to_string(s.face) + " (barycentric " + fmt(b[0]) +
         ", " + fmt(b[1]) + ", " + fmt(b[2]) + "), nearest vertex " + std::to_string(pick.estimate.nearest_vertex) +
         ", " + fmt(scale.to_model(s.distance)) + " from the given point";
}

// More threads than the machine runs at once buy nothing (the result is the
// same for any count) and each costs its own stack and scratch: 100000 took
// 21.7 s and 3.6 GB for a 3K-vertex mesh on 2 cores.
int cap_threads(int requested) {
  const unsigned hw = std::thread::hardware_concurrency();
  if (requested <= 0 || hw == 0 || static_cast<unsigned>(requested) <= hw) return requested;
  std::cerr << "bmd: note: --threads " << requested << " capped at " << hw
            << ", the hardware threads of this machine (the result is the same for any count)\n";
  return static_cast<int>(hw);
}

// Without this check a mesh of isolated points or of faces collapsed to points
// was reported as "sigma_c must be a positive number (got 0.000000)", a usage
// error about an option the user never gave.
void check_edge_units(const std::string& path, double edge, const std::string& instead) {
  if (!instead.empty() && !(edge > 0))
    throw InvalidMesh(path + ": the mesh has no edge of non-zero length, so parameters in mean edge lengths are "
                      "undefined: give them in model units (" + instead + ")");
}

void check_method_edge_units(const std::string& path, double edge, bool used, const std::string& method) {
  if (used && !(edge > 0))
    throw InvalidMesh(path + ": the mesh has no edge of non-zero length, and --method " + method +
                      " measures its lengths in mean edges");
}

std::string noise_level_line(const NoiseLevel& l) {
  std::string t = "noise level: " + fmt(l.sigma) + " (" + fmt(l.sigma_edges, 4) + " mean edges, from " +
                  std::to_string(l.patches_used) + " of " + std::to_string(l.patches) + " patches)";
  // Impulses (a few vertices moved far) read low in the robust level: say their RMS.
  if (l.rms > 1.05 * l.sigma) t += "; RMS with impulses " + fmt(l.rms) + " (" + fmt(l.rms_edges, 4) + " mean edges)";
  return t;
}

namespace {

// Edit distance (insertions, deletions, substitutions): how far a mistyped
// option is from a real one.
std::size_t distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diag = up;
    }
  }
  return row[b.size()];
}

// "unknown option '--itrations' (did you mean --iterations?)" for the first
// argument left over, instead of CLI11's list of every leftover in reverse.
}  // namespace

std::string leftover_message(const CLI::App& cmd) {
  const std::vector<std::string> rest = cmd.remaining();
  for (const std::string& r : rest) {
    if (r.size() < 2 || r[0] != '-') continue;
    const std::string name = r.substr(0, r.find('='));
    std::string best;
    std::size_t best_d = std::max<std::size_t>(2, name.size() / 4) + 1;
    for (const CLI::Option* o : cmd.get_options()) {
      for (const std::string& l : o->get_lnames()) {
        const std::string cand = "--" + l;
        const std::size_t d = distance(name, cand);
        if (d < best_d) best_d = d, best = cand;
      }
    }
    return "unknown option '" + name + "'" + (best.empty() ? "" : " (did you mean " + best + "?)");
  }
  return rest.empty() ? std::string() : "unexpected argument '" + rest.front() + "'";
}


}  // namespace bmd::cli
