#include "internal/plausibility_set.h"

#include <cmath>

#include "hsh/angles.h"
#include "hsh/halfdiff.h"
#include "hshfit/model_evaluation.h"

namespace hshfit::internal {
namespace {

// Radical inverse of k in base b (the Halton sequence's coordinate).
double RadicalInverse(unsigned k, unsigned b) {
  double inv = 1.0 / b, f = inv, x = 0;
  for (; k > 0; k /= b, f *= inv) x += f * double(k % b);
  return x;
}

// Polar angles of the grid: every `step` degrees up to 87, then 88, 89 and
// the top (the horizon region, where the linear fits of specular data dip).
std::vector<double> GridThetas(double step_deg, double top) {
  std::vector<double> t;
  for (double d = 0; d <= 87.0 + 1e-9; d += step_deg) t.push_back(d * hsh::kDegree);
  for (double d : {88.0, 89.0})
    if (d * hsh::kDegree > t.back() + 1e-9) t.push_back(d * hsh::kDegree);
  t.push_back(top);
  return t;
}

}  // namespace

hsh::DirectionPairs PlausibilityPairs(bool isotropic, double top_deg) {
  const double top = top_deg * hsh::kDegree;
  std::vector<std::pair<hsh::Direction, hsh::Direction>> g;
  if (isotropic) {
    const std::vector<double> th = GridThetas(3.0, top);  // 33 polar angles
    for (size_t a = 0; a < th.size(); ++a)
      for (size_t b = a; b < th.size(); ++b)
        for (int k = 0; k <= 24; ++k) g.push_back({{th[a], 0.0}, {th[b], hsh::kPi * k / 24}});
    // A finer grid where both directions graze (theta >= 80 degrees): the
    // half/difference coordinates change fastest there.
    std::vector<double> gz;
    for (double d = 80.0; d <= 89.0 + 1e-9; d += 1.0) gz.push_back(d * hsh::kDegree);
    for (double d : {89.5, 89.75}) gz.push_back(d * hsh::kDegree);
    gz.push_back(top);
    for (size_t a = 0; a < gz.size(); ++a)
      for (size_t b = a; b < gz.size(); ++b)
        for (int k = 0; k <= 72; ++k) g.push_back({{gz[a], 0.0}, {gz[b], hsh::kPi * k / 72}});
    for (unsigned k = 1; k <= 20000; ++k)
      g.push_back({{top * RadicalInverse(k, 2), 0.0},
                   {top * RadicalInverse(k, 3), hsh::kPi * RadicalInverse(k, 5)}});
  } else {
    const std::vector<double> th = GridThetas(7.5, top);  // 15 polar angles
    for (size_t a = 0; a < th.size(); ++a)
      for (int pa = 0; pa < 12; ++pa)
        for (size_t b = a; b < th.size(); ++b)
          for (int pb = 0; pb < 12; ++pb)
            g.push_back({{th[a], 2 * hsh::kPi * pa / 12}, {th[b], 2 * hsh::kPi * pb / 12}});
    for (unsigned k = 1; k <= 40000; ++k)
      g.push_back({{top * RadicalInverse(k, 2), 2 * hsh::kPi * RadicalInverse(k, 3)},
                   {top * RadicalInverse(k, 5), 2 * hsh::kPi * RadicalInverse(k, 7)}});
  }
  // Half/difference nodes: theta_h on MERL's sqrt spacing (dense at the
  // specular peak, theta_h -> 0, where sharp lobes and the half/difference
  // families change fastest), theta_d, phi_d (and phi_h when anisotropic);
  // the pairs above the horizon, isotropic ones rotated to phi_i = 0.
  {
    const int nh = isotropic ? 30 : 20, nd = isotropic ? 30 : 16, npd = isotropic ? 24 : 12, nph = isotropic ? 1 : 12;
    for (int a = 0; a <= nh; ++a)
      for (int b = 0; b <= nd; ++b)
        for (int c = 0; c <= npd; ++c)
          for (int e = 0; e < nph; ++e) {
            hsh::HalfDiff hd;
            hd.theta_h = 0.5 * hsh::kPi * std::pow(double(a) / nh, 2);
            hd.theta_d = std::min(top, 0.5 * hsh::kPi * b / nd);
            hd.phi_d = hsh::kPi * c / npd;
            hd.phi_h = 2 * hsh::kPi * e / nph;
            hsh::Direction in, out;
            if (!hsh::FromHalfDiff(hd, &in, &out) || in.theta > top || out.theta > top) continue;
            if (isotropic) {
              out.phi = std::abs(std::remainder(out.phi - in.phi, 2 * hsh::kPi));
              in.phi = 0;
            }
            g.push_back({in, out});
          }
  }
  hsh::DirectionPairs x(static_cast<Eigen::Index>(g.size()));
  for (size_t k = 0; k < g.size(); ++k) x.set(static_cast<Eigen::Index>(k), g[k].first, g[k].second);
  return x;
}

hsh::DirectionPairs VerificationPairs(bool isotropic) {
  const unsigned n = 150000, n_grazing = 50000;
  const double top = kConstraintTopDeg * hsh::kDegree, low = 80.0 * hsh::kDegree;
  hsh::DirectionPairs x(n + n_grazing);
  for (unsigned k = 0; k < n + n_grazing; ++k) {
    const double lo = k < n ? 0.0 : low;
    const unsigned j = k + 1;
    const double ti = lo + (top - lo) * RadicalInverse(j, 11), to = lo + (top - lo) * RadicalInverse(j, 13);
    if (isotropic)
      x.set(k, {ti, 0.0}, {to, hsh::kPi * RadicalInverse(j, 17)});
    else
      x.set(k, {ti, 2 * hsh::kPi * RadicalInverse(j, 17)}, {to, 2 * hsh::kPi * RadicalInverse(j, 19)});
  }
  return x;
}

std::vector<hsh::Direction> AlbedoIncidences(bool isotropic) {
  std::vector<hsh::Direction> in;
  const double step = isotropic ? 2.0 : 5.0;
  const int n_az = isotropic ? 1 : 12;
  std::vector<double> th;
  for (double d = 0; d <= 85.0 + 1e-9; d += step) th.push_back(d);
  for (double d : {87.0, 88.0, 89.0})
    if (d > th.back() + 1e-9) th.push_back(d);
  for (double t : th)
    for (int a = 0; a < n_az; ++a) in.push_back({t * hsh::kDegree, 2 * hsh::kPi * a / n_az});
  return in;
}

namespace {

// The albedo rule, azimuths relative to the incidence's: 32 Gauss-Legendre
// nodes in mu = cos theta_o on [0, 1] times a composite Gauss-Legendre rule
// in the azimuth graded toward the forward direction phi = pi: panels
// between the distances pi 2^-k from it (k = 0..6) and 0, 8 nodes each, on
// both sides (one side, weights doubled, for the isotropic families, whose
// models depend on |phi_o - phi_i| only). Where both directions graze and
// face each other, u_i + u_o -> 0 and the half vector turns fast, so a
// half/difference model changes within a fraction of a degree of azimuth
// there: a uniform 64-point azimuth rule put a sharp lobe's albedo at
// theta_i = 89.5 degrees at 1.000 where 4096 points give 1.174; this rule
// (56 or 112 azimuths) agrees with 4096 to 3e-4 at every incidence
// (tools/model_albedo.py's reference, the measurement in docs/FITTER.md).
hsh::HemisphereQuadrature MakeAlbedoQuadrature(bool isotropic) {
  std::vector<double> mu, wmu;
  hsh::GaussLegendre(32, 0.0, 1.0, &mu, &wmu);
  std::vector<double> phi, wphi;
  double far = hsh::kPi;
  for (int k = 1; k <= 7; ++k) {
    const double near = k < 7 ? hsh::kPi * std::ldexp(1.0, -k) : 0.0;
    std::vector<double> x, w;
    hsh::GaussLegendre(8, near, far, &x, &w);
    for (size_t j = 0; j < x.size(); ++j) {
      phi.push_back(hsh::kPi - x[j]);
      wphi.push_back(isotropic ? 2 * w[j] : w[j]);
      if (!isotropic) {
        phi.push_back(hsh::kPi + x[j]);
        wphi.push_back(w[j]);
      }
    }
    far = near;
  }
  hsh::HemisphereQuadrature q;
  q.weights.resize(static_cast<Eigen::Index>(mu.size() * phi.size()));
  Eigen::Index k = 0;
  for (size_t t = 0; t < mu.size(); ++t)
    for (size_t p = 0; p < phi.size(); ++p, ++k) {
      q.directions.push_back({std::acos(mu[t]), phi[p]});
      q.weights[k] = wmu[t] * wphi[p];
    }
  return q;
}

}  // namespace

const hsh::HemisphereQuadrature& AlbedoQuadrature(bool isotropic) {
  static const hsh::HemisphereQuadrature iso = MakeAlbedoQuadrature(true), aniso = MakeAlbedoQuadrature(false);
  return isotropic ? iso : aniso;
}

Eigen::MatrixXd BrdfRows(const DesignRows& design, Target target, const hsh::DirectionPairs& x) {
  Eigen::MatrixXd d = design(x);
  if (target != Target::kBrdf) d = TargetFactor(x, target).cwiseInverse().asDiagonal() * d;
  return d;
}

Eigen::MatrixXd AlbedoOperator(const DesignRows& design, Target target, const std::vector<hsh::Direction>& incidences,
                               bool isotropic) {
  const hsh::HemisphereQuadrature& q = AlbedoQuadrature(isotropic);
  const Eigen::Index nq = static_cast<Eigen::Index>(q.directions.size());
  Eigen::VectorXd wcos(nq);
  for (Eigen::Index j = 0; j < nq; ++j) wcos[j] = q.weights[j] * std::cos(q.directions[j].theta);
  Eigen::MatrixXd op;
  for (size_t b = 0; b < incidences.size(); ++b) {
    hsh::DirectionPairs block(nq);
    for (Eigen::Index j = 0; j < nq; ++j) {
      const hsh::Direction& d = q.directions[static_cast<size_t>(j)];
      block.set(j, incidences[b], {d.theta, std::fmod(incidences[b].phi + d.phi, 2 * hsh::kPi)});
    }
    const Eigen::RowVectorXd row = wcos.transpose() * BrdfRows(design, target, block);
    if (b == 0) op.resize(static_cast<Eigen::Index>(incidences.size()), row.size());
    op.row(static_cast<Eigen::Index>(b)) = row;
  }
  return op;
}

}  // namespace hshfit::internal
