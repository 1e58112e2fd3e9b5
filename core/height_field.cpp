#include "height_field.h"

#include <cmath>

namespace bmd::detail {

bool pca_frame(std::span<const Vec3> pts, PcaFrame& f) {
  if (pts.size() < 3) return false;
  f.centre = Eigen::Vector3d::Zero();
  for (const Vec3& p : pts) f.centre += Eigen::Vector3d(p[0], p[1], p[2]);
  f.centre /= static_cast<double>(pts.size());
  Eigen::Matrix3d cov = Eigen::Matrix3d::Zero();
  for (const Vec3& p : pts) {
    const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - f.centre;
    cov += d * d.transpose();
  }
  const Eigen::SelfAdjointEigenSolver<Eigen::Matrix3d> eig(cov);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(1) > 0)) return false;
  f.axes = eig.eigenvectors();
  f.spread = eig.eigenvalues();
  return true;
}

bool pca_normal(std::span<const Vec3> pts, Vec3& normal) {
  PcaFrame f;
  if (!pca_frame(pts, f)) return false;
  normal = Vec3(f.axes(0, 0), f.axes(1, 0), f.axes(2, 0));
  return true;
}

bool fit_height_field(std::span<const Vec3> pts, int terms, std::vector<double>& res,
                      std::span<const Vec3> eval, std::vector<double>* eval_res, Vec3* normal) {
  const std::size_t k = pts.size();
  if (k < static_cast<std::size_t>(terms) + 1) return false;
  PcaFrame f;
  if (!pca_frame(pts, f)) return false;
  const Eigen::Vector3d c = f.centre, n = f.axes.col(0), u = f.axes.col(2), w = f.axes.col(1);
  if (normal) *normal = Vec3(n(0), n(1), n(2));
  // Tangent coordinates scaled to about 1 keep the columns comparable (the
  // quadric's columns would otherwise be radius^2 against 1).
  const double s = 1.0 / std::sqrt(f.spread(2));
  Eigen::MatrixXd a(static_cast<Eigen::Index>(k), terms);
  Eigen::VectorXd z(static_cast<Eigen::Index>(k));
  for (std::size_t i = 0; i < k; ++i) {
    const Eigen::Vector3d d = Eigen::Vector3d(pts[i][0], pts[i][1], pts[i][2]) - c;
    const double x = s * u.dot(d), y = s * w.dot(d);
    const auto r = static_cast<Eigen::Index>(i);
    if (terms == 6) a.row(r) << x * x, x * y, y * y, x, y, 1.0;
    else a.row(r) << x, y, 1.0;
    z(r) = n.dot(d);
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(a);
  if (qr.rank() < terms) return false;
  const Eigen::VectorXd coef = qr.solve(z);
  const Eigen::VectorXd r = z - a * coef;
  res.assign(r.data(), r.data() + k);
  if (eval_res) {
    eval_res->resize(eval.size());
    for (std::size_t i = 0; i < eval.size(); ++i) {
      const Eigen::Vector3d d = Eigen::Vector3d(eval[i][0], eval[i][1], eval[i][2]) - c;
      const double x = s * u.dot(d), y = s * w.dot(d);
      Eigen::VectorXd row(terms);
      if (terms == 6) row << x * x, x * y, y * y, x, y, 1.0;
      else row << x, y, 1.0;
      (*eval_res)[i] = n.dot(d) - row.dot(coef);
    }
  }
  return true;
}

}  // namespace bmd::detail
