// Local surface fits shared by the noise level (noise_level.h) and the
// impulse repair behind the heavy-tailed ranking (eval/despike.h): a PCA
// frame of a point set, and a least-squares height field over its plane.
// Lengths in model units.
#pragma once

#include "mesh.h"

#include <Eigen/Dense>

#include <span>
#include <vector>

namespace bmd::detail {

// The PCA frame of `pts`: centroid, and axes by ascending spread (col 0 is the
// least-squares plane's normal). False when they span no plane.
struct PcaFrame {
  Eigen::Vector3d centre;
  Eigen::Matrix3d axes;
  Eigen::Vector3d spread;  // eigenvalues of the covariance, ascending
};
bool pca_frame(std::span<const Vec3> pts, PcaFrame& f);

// Unit normal of the least-squares plane through `pts`; false when they span
// no plane.
bool pca_normal(std::span<const Vec3> pts, Vec3& normal);

// Least-squares height field over the PCA plane of `pts`: terms = 10 (cubic),
// 6 (quadric) or 3 (plane). Residuals along the plane's normal go to `res`.
// False when the points do not determine the fit (too few, collinear,
// rank-deficient).
// `eval`/`eval_res`: residuals of these points too against the same fit;
// `normal`: the plane's unit normal, the direction of the height residuals.
// Residual::Normal gives each residual as a distance along the fitted
// surface's normal instead, to first order: the height residual divided by
// sqrt(1 + |grad h|^2) at that point. A point moved by e along the surface
// normal where the surface slopes by an angle a lies e / cos(a) above it, so
// on a curved patch the height residuals overstate noise along the normal.
// The gradient is a quadric's of the same points when terms = 10 (a cubic's
// follows the noise near the patch's rim).
enum class Residual { Height, Normal };
bool fit_height_field(std::span<const Vec3> pts, int terms, std::vector<double>& res,
                      std::span<const Vec3> eval = {}, std::vector<double>* eval_res = nullptr,
                      Vec3* normal = nullptr, Residual kind = Residual::Height);

}  // namespace bmd::detail
