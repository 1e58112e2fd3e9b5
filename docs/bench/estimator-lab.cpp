// The estimator lab behind docs/choosing-without-reference.md: for one
// noisy/clean pair, every candidate of the registry's search grids stepped
// up to 12 times, and after each step theta against the clean mesh beside
// the reference-free candidates compared there:
//   v0     the white/smooth estimate (core/reference_free.h)
//   sp2    SURE of the position error along the normals, 2 probes (core/sure.h)
//   v0abs  v0 with |sigma^2 - W| (over-removal counted as error)
//   sgc2   SURE of the face-normal (gradient) error, stiffness of the result
//   sg2    SURE of the face-normal (gradient) error, stiffness of the input
//          (these two with GRADIENT_SURE=1; otherwise in their places:)
//   r2rt   recorrupted-to-recorrupted: mean angle between the face normals
//          of the same steps run on y1 and those of y2, degrees (below)
//   r2rm   the same as the mean squared difference of the unit normals
// A research tool, not part of the product: it prints CSV rows
//   pair,label,iteration,theta,v0,sp2,v0abs,sgc2,sg2,0
// and estimator-lab.py ranks the candidates by each. Environment: USE_RMS=1
// takes the noise RMS (noise_level.h) instead of the robust level,
// TRUE_SIGMA=1 the true level given as the fourth argument, UNIFORM=1 an
// equilateral stiffness, NOISE_ONLY=1 prints the noise levels and stops,
// DESPIKE=1 builds r2r's y2 from the input with its impulses repaired
// (despike.h) and draws z at the robust level (the product's heavy-tailed
// ranking; with USE_RMS=1 as the product), NO_PERT=1 skips SURE's runs.
// Build (from the repository, after the project's build), one line:
//   g++ -std=c++20 -O2 -I. -D_USE_MATH_DEFINES docs/bench/estimator-lab.cpp -o /tmp/estimator-lab
//       build/core/libbmd_core.a -lOpenMeshCore -lOpenMeshTools -lgmpxx -lmpfr -lgmp
//       -ltinyobjloader_double -lembree3 -ltbb -lpthread
#include "core/eval/evaluate.h"
#include "core/io/io.h"
#include "core/methods/methods.h"
#include "core/noise_level.h"
#include "core/eval/reference_free.h"
#include "core/eval/despike.h"
#include "core/filter/bilateral.h"
#include "core/smoothing/common.h"
#include <cmath>
#include <cstdio>
#include <iostream>
#include <mutex>
#include <random>
#include <sstream>
#include <thread>
#include <atomic>
using namespace bmd;

struct Var { double v[8]; };

int main(int argc, char** argv) {
  Mesh noisy = load_mesh(argv[1]);
  Mesh clean = load_mesh(argv[2]);
  std::string name = argv[3];
  double true_sigma = argc > 4 ? atof(argv[4]) : NAN;
  Evaluator ev(clean, 1);
  auto nl = measured_noise_level(noisy);
  double sigma = nl ? (getenv("USE_RMS") ? nl->rms : nl->sigma) : 0;
  if (getenv("NOISE_ONLY")) { printf("#%s robust %.4f rms %.4f true %s\n", name.c_str(), nl ? nl->sigma_edges : -1, nl ? nl->rms_edges : -1, argc > 4 ? argv[4] : "?"); return 0; }
  if (getenv("TRUE_SIGMA") && argc > 4 && atof(argv[4]) > 0) sigma = atof(argv[4]) * mean_edge_length(noisy) * (getenv("IMPULSE_RMS") ? 1 : 1);
  double me = mean_edge_length(noisy);
  auto x0 = positions(noisy);
  auto n0 = filter_normals(noisy, 1, NormalWeighting::Area, 1);
  auto adj = detail::build_adjacency(noisy);
  size_t n = x0.size();
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0, 1);
  const int P = 2;
  std::vector<std::vector<double>> bs(P, std::vector<double>(n));
  for (auto& b : bs) for (auto& x : b) x = g(rng);
  double eps = 0.05 * sigma;
  std::vector<Mesh> perts(P, noisy);
  for (int q = 0; q < P; ++q)
  for (size_t i = 0; i < n; ++i) {
    auto p = perts[q].point(Mesh::VertexHandle(int(i)));
    for (int k = 0; k < 3; ++k) p[k] += eps * bs[q][i] * n0[i][k];
    perts[q].set_point(Mesh::VertexHandle(int(i)), p);
  }
  // Recorrupted-to-recorrupted (Pang, Zheng, Quan, Ji, CVPR 2021): with z ~
  // N(0, I) along the input's normals, y1 = x0 + alpha sigma z and
  // y2 = x0 - sigma z / alpha carry independent noise when the input's is
  // Gaussian of level sigma, so a method run on y1 and compared with y2 is
  // compared with an independent noisy copy: the comparison's expectation
  // is the error at level sigma sqrt(1 + alpha^2) plus a constant that does
  // not depend on the method (to first order in the normals).
  const double alpha = getenv("R2R_ALPHA") ? atof(getenv("R2R_ALPHA")) : 0.5;
  Mesh y1 = noisy, y2 = noisy;
  const bool despiked = getenv("DESPIKE") != nullptr;
  double zsigma = sigma;
  if (despiked) {
    // the bulk's level for the added noise; the impulses leave y2
    zsigma = nl ? nl->sigma : sigma;
    const DespikeResult d = despike(noisy, {.sigma = zsigma});
    set_positions(y2, d.positions);
    printf("#%s despiked %zu of %zu zsigma_edges %.4f\n", name.c_str(), d.moved, d.positions.size(), zsigma / mean_edge_length(noisy));
  }
  {
    std::mt19937_64 rz(getenv("R2R_SEED") ? std::strtoull(getenv("R2R_SEED"), nullptr, 10) : 11);
    for (size_t i = 0; i < n; ++i) {
      const double z = g(rz);
      auto p1 = y1.point(Mesh::VertexHandle(int(i))), p2 = y2.point(Mesh::VertexHandle(int(i)));
      for (int k = 0; k < 3; ++k) p1[k] += alpha * zsigma * z * n0[i][k], p2[k] -= zsigma / alpha * z * n0[i][k];
      y1.set_point(Mesh::VertexHandle(int(i)), p1);
      y2.set_point(Mesh::VertexHandle(int(i)), p2);
    }
  }
  auto face_normals = [&](const Mesh& m) {
    std::vector<Vec3> fn(adj.n_faces);
    for (size_t f = 0; f < adj.n_faces; ++f) {
      const auto& c = adj.faces[f];
      Vec3 a = m.point(Mesh::VertexHandle(c[0])), b = m.point(Mesh::VertexHandle(c[1])), d = m.point(Mesh::VertexHandle(c[2]));
      Vec3 cr = cross(b - a, d - a); double l = cr.norm();
      fn[f] = l > 0 ? cr / l : Vec3(0, 0, 0);
    }
    return fn;
  };
  const std::vector<Vec3> fn2 = face_normals(y2);
  auto r2r = [&](const Mesh& m, double* ms) {
    auto fn1 = face_normals(m);
    double ang = 0, sq = 0;
    for (size_t f = 0; f < fn1.size(); ++f) {
      double c = std::max(-1.0, std::min(1.0, dot(fn1[f], fn2[f])));
      ang += std::acos(c) * 180 / M_PI;
      sq += (fn1[f] - fn2[f]).sqrnorm();
    }
    *ms = sq / double(fn1.size());
    return ang / double(fn1.size());
  };
  // K = sum over faces of the gradient Gram (e_a.e_b)/(4A^2) on the input
  struct FK { int v[3]; double G[3][3]; };
  std::vector<FK> fk;
  double trK = 0; size_t nf = 0;
  for (auto& f : adj.faces) {
    FK q; for (int a=0;a<3;++a) q.v[a]=f[a];
    Vec3 P0=x0[f[0]],P1=x0[f[1]],P2=x0[f[2]];
    Vec3 E[3] = {P2-P1, P0-P2, P1-P0};
    Vec3 cr = cross(E[2], -E[1]); double A2 = dot(cr,cr); // (2A)^2
    if (!(A2 > 0)) continue;
    for(int a=0;a<3;++a)for(int c2=0;c2<3;++c2) q.G[a][c2]=(getenv("UNIFORM") ? (a==c2?4.0:-2.0)/(3*me*me) : dot(E[a],E[c2])/A2);
    for(int a=0;a<3;++a) trK+=q.G[a][a];
    fk.push_back(q); ++nf;
  }
  auto Kcur = [&](const Mesh& m, const std::vector<double>& u, const std::vector<double>& w, double* tr) {
    double acc=0, t=0;
    for (auto& f : adj.faces) {
      Vec3 P[3]; for(int a=0;a<3;++a){ auto p=m.point(Mesh::VertexHandle(f[a])); P[a]=Vec3(p[0],p[1],p[2]); }
      Vec3 E[3] = {P[2]-P[1], P[0]-P[2], P[1]-P[0]};
      Vec3 cr = cross(E[2], -E[1]); double A2 = dot(cr,cr);
      if (!(A2 > 0)) continue;
      for(int a=0;a<3;++a)for(int c2=0;c2<3;++c2){ double G=dot(E[a],E[c2])/A2; acc+=u[f[a]]*G*w[f[c2]]; if(a==c2) t+=G; }
    }
    if (tr) *tr = t;
    return acc; };
  // The removed height along the input's normals.
  auto dof = [&](const Mesh& m) {
    std::vector<double> d(n);
    for (size_t i = 0; i < n; ++i) {
      auto p = m.point(Mesh::VertexHandle(int(i)));
      d[i] = (x0[i][0]-p[0])*n0[i][0]+(x0[i][1]-p[1])*n0[i][1]+(x0[i][2]-p[2])*n0[i][2];
    }
    return d;
  };
  auto Kdot = [&](const std::vector<double>& u, const std::vector<double>& w) {
    double s=0; for (auto& q: fk) for(int a=0;a<3;++a)for(int c2=0;c2<3;++c2) s+=u[q.v[a]]*q.G[a][c2]*w[q.v[c2]]; return s; };
  
  ReferenceFreeEstimator est(noisy, sigma > 0 ? sigma : 1);
  if (!(sigma>0)) { printf("#%s no sigma\n", name.c_str()); return 0; }
  std::vector<std::pair<const MethodInfo*, MethodSettings>> cands;
  for (const MethodInfo& m : methods()) {
    if (!m.search_grid) continue;
    try { for (auto& s : m.search_grid(m, sigma / me)) cands.push_back({&m, s}); } catch (const std::exception& e) { printf("#%s grid %s failed %s\n", name.c_str(), m.name.c_str(), e.what()); }
  }
  std::vector<std::string> out(cands.size());
  std::atomic<size_t> next{0};
  auto work = [&]() {
    for (size_t ci; (ci = next++) < cands.size();) {
      std::ostringstream os;
      auto& [mi, s] = cands[ci];
      std::string label = s.name() + " " + options_string(s);
      try {
        Mesh m = noisy; std::vector<Mesh> mp = perts; Mesh my = y1;
        auto st = mi->make(m, s, {});
        auto sty = mi->make(my, s, {});
        std::vector<std::unique_ptr<MethodStepper>> stp; for (auto& x : mp) stp.push_back(mi->make(x, s, {}));
        int its = std::min(12, mi->search_iterations);
        for (int it = 0; it <= its; ++it) {
          if (it > 0) { st->step(m, {}, true, 1); sty->step(my, {}, true, 1); if (!getenv("NO_PERT")) for (int q=0;q<P;++q) stp[q]->step(mp[q], {}, true, 1); }
          double r2r_ms = 0; const double r2r_theta = r2r(my, &r2r_ms);
          double theta = ev.evaluate(m).theta_deg;
          auto e0 = est.evaluate(m);
          auto d = dof(m);
          double sig2 = sigma*sigma;
          double s_d2=0; for (size_t i=0;i<n;++i) s_d2+=d[i]*d[i];
          const bool grad = getenv("GRADIENT_SURE") != nullptr;
          double dKd = grad ? Kdot(d,d) : 0;
          double sp[P], sg[P], sc[P]; double trc=0; double dKcd = grad ? Kcur(m, d, d, &trc) : 0;
          for (int q=0;q<P;++q) {
            auto dp = dof(mp[q]); auto& b = bs[q];
            std::vector<double> dd(n); for (size_t i=0;i<n;++i) dd[i] = (dp[i]-d[i]) / eps + b[i];
            double s_bd=0; for (size_t i=0;i<n;++i) s_bd+=b[i]*dd[i];
            sp[q] = s_d2/n - 2*sig2*s_bd/n + sig2;
            sg[q] = grad ? (dKd - 2*sig2*Kdot(b,dd) + sig2*trK)/nf : 0;
            sc[q] = grad ? (dKcd - 2*sig2*Kcur(m,b,dd,nullptr) + sig2*trc)/nf : 0;
          }
          double sure_pos2=(sp[0]+sp[1])/2, sure_g2=(sg[0]+sg[1])/2;
char buf[512];
          snprintf(buf, sizeof buf, "%s,%s,%d,%.5f,%.6g,%.6g,%.6g,%.6g,%.6g,%.6g\n", name.c_str(), label.c_str(), it, theta,
                   e0.estimate/me, sure_pos2/(me*me), std::sqrt(std::abs(sig2 - e0.white_rms*e0.white_rms) + e0.smooth_rms*e0.smooth_rms)/me, grad ? (sc[0]+sc[1])/2 : r2r_theta, grad ? sure_g2 : r2r_ms, 0.0);
          os << buf;
        }
      } catch (const std::exception& e) { os << "#" << label << " failed " << e.what() << "\n"; }
      out[ci] = os.str();
    }
  };
  std::thread t1(work), t2(work); t1.join(); t2.join();
  printf("#%s sigma_est_edges %.4f true %.4f\n", name.c_str(), sigma/me, true_sigma);
  for (auto& s : out) fputs(s.c_str(), stdout);
}
