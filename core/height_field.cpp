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

namespace {

// The fit's basis at tangent coordinates (x, y), highest order first, and
// its gradient: row(terms) and d/dx, d/dy of it.
void basis(int terms, double x, double y, double* row, double* dx, double* dy) {
  int i = 0;
  auto put = [&](double v, double vx, double vy) { row[i] = v, dx[i] = vx, dy[i] = vy, ++i; };
  if (terms == 10) {
    put(x * x * x, 3 * x * x, 0);
    put(x * x * y, 2 * x * y, x * x);
    put(x * y * y, y * y, 2 * x * y);
    put(y * y * y, 0, 3 * y * y);
  }
  if (terms >= 6) {
    put(x * x, 2 * x, 0);
    put(x * y, y, x);
    put(y * y, 0, 2 * y);
  }
  put(x, 1, 0);
  put(y, 0, 1);
  put(1, 0, 0);
}

// One least-squares height field over a PCA frame.
struct Fit {
  Eigen::Vector3d c, n, u, w;
  double s = 0;  // tangent coordinates per model unit
  int terms = 0;
  Eigen::VectorXd coef;
  Eigen::MatrixXd a;  // the design matrix of the fitted points
  Eigen::VectorXd z;  // their heights

  // Tangent coordinates and height of p.
  double local(const Vec3& p, double& x, double& y) const {
    const Eigen::Vector3d d = Eigen::Vector3d(p[0], p[1], p[2]) - c;
    x = s * u.dot(d), y = s * w.dot(d);
    return n.dot(d);
  }
  // 1 / sqrt(1 + |grad h|^2) at p: a height over the fit times this is the
  // distance along the fit's normal, to first order.
  double normal_factor(const Vec3& p) const {
    double x, y, row[10], dx[10], dy[10];
    local(p, x, y);
    basis(terms, x, y, row, dx, dy);
    double gx = 0, gy = 0;
    for (int j = 0; j < terms; ++j) gx += coef(j) * dx[j], gy += coef(j) * dy[j];
    return 1 / std::sqrt(1 + s * s * (gx * gx + gy * gy));
  }
};

bool solve(std::span<const Vec3> pts, int terms, Fit& fit) {
  const std::size_t k = pts.size();
  if (k < static_cast<std::size_t>(terms) + 1) return false;
  PcaFrame f;
  if (!pca_frame(pts, f)) return false;
  fit.c = f.centre, fit.n = f.axes.col(0), fit.u = f.axes.col(2), fit.w = f.axes.col(1);
  // Tangent coordinates scaled to about 1 keep the columns comparable (the
  // quadric's columns would otherwise be radius^2 against 1).
  fit.s = 1.0 / std::sqrt(f.spread(2));
  fit.terms = terms;
  fit.a.resize(static_cast<Eigen::Index>(k), terms);
  fit.z.resize(static_cast<Eigen::Index>(k));
  double row[10], dx[10], dy[10];
  for (std::size_t i = 0; i < k; ++i) {
    double x, y;
    const auto r = static_cast<Eigen::Index>(i);
    fit.z(r) = fit.local(pts[i], x, y);
    basis(terms, x, y, row, dx, dy);
    for (int j = 0; j < terms; ++j) fit.a(r, j) = row[j];
  }
  const Eigen::ColPivHouseholderQR<Eigen::MatrixXd> qr(fit.a);
  if (qr.rank() < terms) return false;
  fit.coef = qr.solve(fit.z);
  return true;
}

}  // namespace

bool fit_height_field(std::span<const Vec3> pts, int terms, std::vector<double>& res,
                      std::span<const Vec3> eval, std::vector<double>* eval_res, Vec3* normal, Residual kind) {
  if (terms != 3 && terms != 6 && terms != 10) return false;
  Fit fit;
  if (!solve(pts, terms, fit)) return false;
  if (normal) *normal = Vec3(fit.n(0), fit.n(1), fit.n(2));
  // The slope is the quadric's even under a cubic: a cubic's gradient near
  // the patch's rim follows the noise (on a noisy plane it read the noise 2 %
  // low at 0.3 mean edges), a quadric's far less.
  Fit slope_fit;
  const Fit* slope = &fit;
  if (kind == Residual::Normal && terms > 6) {
    if (!solve(pts, 6, slope_fit)) return false;
    slope = &slope_fit;
  }
  const std::size_t k = pts.size();
  const Eigen::VectorXd r = fit.z - fit.a * fit.coef;
  res.assign(r.data(), r.data() + k);
  if (kind == Residual::Normal)
    for (std::size_t i = 0; i < k; ++i) res[i] *= slope->normal_factor(pts[i]);
  if (eval_res) {
    eval_res->resize(eval.size());
    Eigen::VectorXd b(terms);
    double row[10], dx[10], dy[10];
    for (std::size_t i = 0; i < eval.size(); ++i) {
      double x, y;
      const double h = fit.local(eval[i], x, y);
      basis(terms, x, y, row, dx, dy);
      for (int j = 0; j < terms; ++j) b(j) = row[j];
      (*eval_res)[i] = h - b.dot(fit.coef);
      if (kind == Residual::Normal) (*eval_res)[i] *= slope->normal_factor(eval[i]);
    }
  }
  return true;
}

}  // namespace bmd::detail
