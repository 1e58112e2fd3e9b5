// Recorrupted-to-recorrupted (recorrupted.h): y1, y2 and the normals' score.
#include "core/eval/recorrupted.h"

#include "core/errors.h"
#include "core/eval/despike.h"
#include "core/filter/bilateral.h"
#include "core/random.h"

#include <cmath>
#include <string>

namespace bmd {

namespace {

// Face f's unit normal; zero for a face of no area (or not finite).
Vec3 unit_normal(const Mesh& m, Mesh::FaceHandle f) {
  const Vec3 n = m.calc_face_normal(f);
  return std::isfinite(n.sqrnorm()) ? n : Vec3(0, 0, 0);
}

// The largest tilt of a target, |dn| (tan 84 degrees): on a sliver, where
// |N| is tiny, the linear part grows without bound and one face would
// outweigh the mesh (an exact unit normal never does). The cap is odd in
// dn, so E_z t = n(b) still holds. Measured on the choice table: the same
// choices but one (a better one); a cap of 1 cost two pairs.
constexpr double kMaxTilt = 10;

// The unit normal of the triangle (p0 + d0, p1 + d1, p2 + d2) to first order
// in the displacements d: n + (I - n n^T) dN / |N|, with N the cross product
// of p's edges and dN its linear part, the tilt capped. Zero where p has no
// area or the result is not finite.
Vec3 linearised_normal(const Vec3 (&p)[3], const Vec3 (&d)[3]) {
  const Vec3 e1 = p[1] - p[0], e2 = p[2] - p[0];
  const Vec3 N = e1 % e2;
  const double len = N.norm();
  if (!(len > 0) || !std::isfinite(len)) return Vec3(0, 0, 0);
  const Vec3 n = N / len;
  const Vec3 dN = (d[1] - d[0]) % e2 + e1 % (d[2] - d[0]);
  Vec3 dn = (dN - n * (n | dN)) / len;
  const double tilt = dn.norm();
  if (!std::isfinite(tilt)) return Vec3(0, 0, 0);
  if (tilt > kMaxTilt) dn *= kMaxTilt / tilt;
  return n + dn;
}

}  // namespace

RecorruptedPair::RecorruptedPair(const Mesh& input, double sigma, double alpha, std::uint64_t seed,
                                 NoiseModel model, double tangential) {
  const bool impulses = model == NoiseModel::WithImpulses;
  if (!(impulses ? sigma >= 0 : sigma > 0) || !std::isfinite(sigma))
    throw InvalidArgument(std::string("recorrupted pair: the noise level must be a finite number ") +
                          (impulses ? ">= 0" : "> 0") + " (got " + std::to_string(sigma) + ")");
  if (!(alpha > 0) || !std::isfinite(alpha))
    throw InvalidArgument("recorrupted pair: alpha must be a finite number > 0 (got " + std::to_string(alpha) + ")");
  if (!(tangential >= 0) || !std::isfinite(tangential))
    throw InvalidArgument("recorrupted pair: the tangential noise level must be a finite number >= 0 (got " +
                          std::to_string(tangential) + ")");
  sigma_ = sigma;
  alpha_ = alpha;
  const std::vector<Vec3> x0 = positions(input);
  const std::vector<Vec3> n0 = filter_normals(input, 1, NormalWeighting::Area, 1);  // the 1-ring's area-weighted normals
  // y2's base: the input, or the input with its impulses repaired.
  std::vector<Vec3> base;
  if (impulses) {
    DespikeResult d = despike(input, {.sigma = sigma});
    impulses_ = d.moved;
    base = std::move(d.positions);
  }
  const std::vector<Vec3>& b2 = impulses ? base : x0;
  detail::Rng rng{seed};
  y1_.resize(x0.size());
  std::vector<Vec3> d2(x0.size());  // y2 - its base
  for (std::size_t i = 0; i < x0.size(); ++i) {
    const double z = rng.gaussian();
    if (tangential == 0) {
      y1_[i] = x0[i] + n0[i] * (alpha_ * sigma_ * z);
      d2[i] = n0[i] * (-sigma_ / alpha_ * z);
      continue;
    }
    // Noise in every direction: two more draws along a frame (t1, t2) of the
    // tangent plane; none off the faces, where n is zero.
    const Vec3& n = n0[i];
    Vec3 t1(0, 0, 0);
    if (n.sqrnorm() > 0) {
      const Vec3 a = std::abs(n[0]) < 0.9 ? Vec3(1, 0, 0) : Vec3(0, 1, 0);  // not along n
      t1 = (a - n * (a | n)).normalize();
    }
    const Vec3 t2 = n % t1;
    const double z1 = rng.gaussian(), z2 = rng.gaussian();
    const Vec3 add = n * (sigma_ * z) + (t1 * z1 + t2 * z2) * tangential;
    y1_[i] = x0[i] + add * alpha_;
    d2[i] = add * (-1.0 / alpha_);
  }
  // y2's normals to first order in the added noise (the header says why).
  target_.resize(input.n_faces());
  for (auto f : input.faces()) {
    Vec3 p[3], d[3];
    int k = 0;
    for (auto v : input.fv_range(f)) {
      p[k] = b2[std::size_t(v.idx())];
      d[k] = d2[std::size_t(v.idx())];
      if (++k == 3) break;
    }
    target_[std::size_t(f.idx())] = k == 3 ? linearised_normal(p, d) : Vec3(0, 0, 0);
  }
}

void RecorruptedPair::corrupt(Mesh& m) const {
  if (m.n_vertices() != y1_.size())
    throw InvalidArgument("recorrupted pair: the mesh to corrupt has " + std::to_string(m.n_vertices()) +
                          " vertices, the input " + std::to_string(y1_.size()));
  set_positions(m, y1_);
}

double RecorruptedPair::score(const Mesh& result, std::span<const char> faces) const {
  if (!faces.empty() && faces.size() != target_.size())
    throw InvalidArgument("recorrupted pair: a face mask of " + std::to_string(faces.size()) + " for " +
                          std::to_string(target_.size()) + " faces");
  if (result.n_vertices() != y1_.size() || result.n_faces() != target_.size())
    throw InvalidArgument("recorrupted pair: the result needs the input's connectivity (" +
                          std::to_string(y1_.size()) + " vertices, " + std::to_string(target_.size()) +
                          " faces; got " + std::to_string(result.n_vertices()) + " and " +
                          std::to_string(result.n_faces()) + ")");
  double sum = 0;
  std::size_t count = 0;
  for (auto f : result.faces()) {
    const Vec3& t = target_[std::size_t(f.idx())];
    if (t.sqrnorm() == 0) continue;  // no normal to compare with, for any candidate
    if (!faces.empty() && !faces[std::size_t(f.idx())]) continue;
    const Vec3 n = unit_normal(result, f);
    // A face the method collapsed counts as a right angle (as theta counts
    // it), so that collapsing faces cannot lower the score. The target is a
    // unit normal plus a perpendicular part, so |t|^2 >= 1.
    sum += n.sqrnorm() == 0 ? 1.0 + t.sqrnorm() : (n - t).sqrnorm();
    ++count;
  }
  return count ? sum / double(count) : 0.0;
}

}  // namespace bmd
