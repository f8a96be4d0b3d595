// paper_study: the seed paper's experiments (issue 7 item 3) on the
// well-defined measures of CONVENTIONS 5, printed as one JSON object for
// tools/paper_study.py (which writes docs/PAPER.md and its figures).
//
//   paper_study [--quick] [--skin-count N] [--seed S] [--level L]
//
// Measures, for an isotropic BRDF f (phi_i = 0, dphi = phi_o):
//
// - Slice fraction (CONVENTIONS 5), P_N the orthogonal projection onto the
//   single-hemisphere functions of order <= N:
//     e_N(theta_i) = 1 - ||f(u_i,.) - P_N f(u_i,.)||^2 / ||f(u_i,.)||^2
//                  = sum_{n <= N, m} c_nm^2 / ||f(u_i,.)||^2,
//   HSH: c_nm = <f, H_n^m>, (N+1)^2 functions; Zernike: c_nl = <f, Z_n^l Phi_l>,
//   n - l even, (N+1)(N+2)/2 functions (zernike.h; orthonormal on the
//   hemisphere). The slice of an isotropic BRDF is even in phi_o, so only the
//   cosine functions (m >= 0) are non-zero and
//     c_nm = s_m int_0^{pi/2} Y_n^m(theta_o) g_m(theta_o) sin theta_o d theta_o,
//     g_m(theta_o) = int_0^{2 pi} f(theta_i, theta_o, phi) cos(m phi) d phi,
//   s_0 = 1, s_m = sqrt(2), Y = T (legendre.h) or Z (zernike.h).
//   Averaged over incidence with solid-angle weights (sin theta_i d theta_i)
//   over non-grazing (theta_i <= 70 degrees) and grazing (> 70) incidence.
// - Captured energy E_N = sum of squared coefficients of the isotropic
//   reciprocal basis (isotropic-hsh, zernike-iso; basis.h) of order <= N:
//     a_mnp = s_m (M^m_np + M^m_pn) / sqrt(2 + 2 delta_np),   n <= p,
//     M^m_np = 2 pi int int Y_n^m(theta_i) Y_p^m(theta_o) g_m(theta_i, theta_o)
//              sin theta_i sin theta_o d theta_i d theta_o.
//   Finite (the coefficients are) although the total energy is not.
//
// Quadrature: composite Gauss-Legendre (quadrature.h, q nodes per panel) in
// theta_i, theta_o and phi, with panel breakpoints where the integrands have
// kinks or peaks: theta_o = theta_i (Oren-Nayar's min/max, Cook-Torrance's
// specular peak), phi = pi/2 (Oren-Nayar's max(0, cos)), phi = pi (the
// specular plane), graded geometrically towards theta_i, phi = pi and the
// horizon. `level` L splits every panel into L equal panels; the study runs
// selected BRDFs at L and 2L and reports the changes (the quadrature error).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>
#include <sstream>
#include <string>
#include <vector>

#include "hsh/basis.h"
#include "hsh/direction.h"
#include "hsh/hsh.h"
#include "hsh/legendre.h"
#include "hsh/quadrature.h"
#include "hsh/zernike.h"
#include "hshfit/analytic_brdf.h"
#include "hshfit/sampling.h"

namespace {

using hsh::kPi;
const double kDeg = kPi / 180.0;

// ---------------------------------------------------------------- quadrature

// A 1D rule: nodes x and weights w (for d x, no sin factor).
struct Rule {
  std::vector<double> x, w;
  int size() const { return static_cast<int>(x.size()); }
};

// Composite Gauss-Legendre: `q` nodes on each panel between consecutive
// (sorted, deduplicated) breakpoints, each panel split into `level` equal ones.
Rule Composite(std::vector<double> breaks, int q, int level) {
  std::sort(breaks.begin(), breaks.end());
  std::vector<double> b;
  for (double v : breaks) {
    if (b.empty() || v - b.back() > 1e-12) b.push_back(v);
  }
  Rule r;
  std::vector<double> nodes, weights;
  for (size_t k = 0; k + 1 < b.size(); ++k) {
    const double h = (b[k + 1] - b[k]) / level;
    for (int l = 0; l < level; ++l) {
      const double lo = b[k] + l * h;
      const double hi = (l + 1 == level) ? b[k + 1] : lo + h;
      hsh::GaussLegendre(q, lo, hi, &nodes, &weights);
      r.x.insert(r.x.end(), nodes.begin(), nodes.end());
      r.w.insert(r.w.end(), weights.begin(), weights.end());
    }
  }
  return r;
}

struct QuadratureConfig {
  int q = 12;             // Gauss nodes per panel
  int level = 1;          // inner (theta_o, phi) panel splitting
  int level_outer = 1;    // theta_i panel splitting
  int uniform_panels = 16;  // uniform panels on [0, pi/2] (theta) and [0, pi] (phi)
  int peak_grading = 6;   // geometric breakpoints towards theta_i and phi = pi
  int horizon_grading = 6;  // geometric theta_i panels towards 90 degrees
};

// theta_i rule on [0, pi/2): uniform panels on [0, 70 deg]; on the grazing
// part geometric panels towards 90 degrees (ratio 1/4), where the slice
// moments of Oren-Nayar grow logarithmically.
Rule IncidenceRule(const QuadratureConfig& c) {
  std::vector<double> b;
  const int n_ng = std::max(2, c.uniform_panels / 4);
  for (int k = 0; k <= n_ng; ++k) b.push_back(hsh::kGrazingTheta * k / n_ng);
  double d = kPi / 2 - hsh::kGrazingTheta;
  for (int k = 1; k <= c.horizon_grading; ++k) {
    d /= 4;
    b.push_back(kPi / 2 - d);
  }
  b.push_back(kPi / 2);
  return Composite(b, c.q, c.level_outer);
}

// theta_o rule for one theta_i: uniform panels, theta_i, geometric grading
// towards theta_i from both sides (scale 0.4 rad down to 0.4 / 2^peak_grading),
// and towards theta_i from below on the scale of its distance to the horizon
// (Oren-Nayar's tan theta_o just below theta_i close to grazing).
Rule OutgoingThetaRule(double theta_i, const QuadratureConfig& c) {
  std::vector<double> b = {0.0, kPi / 2, theta_i};
  for (int k = 1; k < c.uniform_panels; ++k) b.push_back(kPi / 2 * k / c.uniform_panels);
  double d = 0.4;
  for (int k = 0; k < c.peak_grading; ++k, d /= 2) {
    if (theta_i - d > 0) b.push_back(theta_i - d);
    if (theta_i + d < kPi / 2) b.push_back(theta_i + d);
  }
  const double eps = kPi / 2 - theta_i;
  for (double s = eps; s < 0.4 && theta_i - s > 0; s *= 2) b.push_back(theta_i - s);
  // Towards the horizon (ratio 1/4): the HSH functions with odd m carry a
  // factor sqrt(cos theta), whose derivatives blow up at theta = pi/2.
  double h = 0.2;
  for (int k = 0; k < c.horizon_grading; ++k, h /= 4) b.push_back(kPi / 2 - h);
  std::vector<double> kept;
  for (double v : b) {
    if (v >= 0 && v <= kPi / 2) kept.push_back(v);
  }
  return Composite(kept, c.q, c.level);
}

// phi rule on [0, pi] (the slice is even in phi): uniform panels, pi/2,
// geometric grading towards pi (ratio 1/4, from 0.4 rad down to
// 0.4 / 4^(1.5 peak_grading)): close to grazing the Cook-Torrance lobe is
// only ~ m (cos theta_i + cos theta_o) wide in phi around pi.
Rule AzimuthRule(const QuadratureConfig& c) {
  std::vector<double> b = {0.0, kPi / 2, kPi};
  for (int k = 1; k < c.uniform_panels; ++k) b.push_back(kPi * k / c.uniform_panels);
  double d = 0.4;
  for (int k = 0; k < (3 * c.peak_grading) / 2; ++k, d /= 4) b.push_back(kPi - d);
  return Composite(b, c.q, c.level);
}

// ------------------------------------------------------------- the measures

// f(theta_i, theta_o, dphi), isotropic.
using IsoBrdf = std::function<double(double, double, double)>;

IsoBrdf FromAnalytic(std::shared_ptr<hshfit::AnalyticBrdf> f) {
  return [f](double ti, double to, double phi) {
    return f->Evaluate(hsh::Direction{ti, 0.0}, hsh::Direction{to, phi});
  };
}

struct Orders {
  int hsh = 16;      // largest HSH order
  int zernike = 24;  // largest Zernike order
  int m_max() const { return std::max(hsh, zernike); }
};

// Slice moments at one theta_i.
struct Slice {
  double norm2 = 0;                 // ||f(u_i, .)||^2
  std::vector<double> hsh_h;        // int Y_n^m g_m sin, LegendreIndex(n, m)
  std::vector<double> zer_h;        // the same with Z_n^l, ZernikeRadialIndex(n, l)
  std::vector<double> e_hsh, e_zer;  // e_N, N = 0..order
};

double Sm(int m) { return m == 0 ? 1.0 : std::sqrt(2.0); }

// Everything the slice at theta_i needs; phi rule and cos table shared.
class SliceEngine {
 public:
  SliceEngine(const QuadratureConfig& c, const Orders& o) : config_(c), orders_(o) {
    phi_ = AzimuthRule(c);
    const int mm = o.m_max();
    cos_.resize(static_cast<size_t>(mm + 1) * phi_.size());
    for (int m = 0; m <= mm; ++m) {
      for (int k = 0; k < phi_.size(); ++k) cos_[m * phi_.size() + k] = std::cos(m * phi_.x[k]);
    }
  }

  Slice Compute(const IsoBrdf& f, double theta_i) const {
    const Rule th = OutgoingThetaRule(theta_i, config_);
    const int nt = th.size(), np = phi_.size(), mm = orders_.m_max();
    // g[m * nt + j] = int_0^{2 pi} f cos(m phi) d phi at theta_o = th.x[j].
    std::vector<double> g(static_cast<size_t>(mm + 1) * nt, 0.0), fv(np);
    Slice s;
    for (int j = 0; j < nt; ++j) {
      double f2 = 0;
      for (int k = 0; k < np; ++k) {
        fv[k] = f(theta_i, th.x[j], phi_.x[k]);
        f2 += phi_.w[k] * fv[k] * fv[k];
      }
      for (int m = 0; m <= mm; ++m) {
        const double* c = &cos_[m * np];
        double acc = 0;
        for (int k = 0; k < np; ++k) acc += phi_.w[k] * fv[k] * c[k];
        g[m * nt + j] = 2 * acc;  // [0, 2 pi] = 2 x [0, pi] (even in phi)
      }
      s.norm2 += th.w[j] * std::sin(th.x[j]) * 2 * f2;
    }
    std::vector<double> wsin(nt);
    for (int j = 0; j < nt; ++j) wsin[j] = th.w[j] * std::sin(th.x[j]);
    // HSH moments.
    const int lh = hsh::LegendreCount(orders_.hsh);
    std::vector<double> t(static_cast<size_t>(lh) * nt);
    hsh::HemisphericalLegendreBatch(orders_.hsh, th.x.data(), nt, t.data(), nt);
    s.hsh_h.assign(lh, 0.0);
    for (int n = 0; n <= orders_.hsh; ++n) {
      for (int m = 0; m <= n; ++m) {
        const int k = hsh::LegendreIndex(n, m);
        double acc = 0;
        for (int j = 0; j < nt; ++j) acc += wsin[j] * t[k * nt + j] * g[m * nt + j];
        s.hsh_h[k] = acc;
      }
    }
    // Zernike moments.
    const int lz = hsh::ZernikeRadialCount(orders_.zernike);
    std::vector<double> z(static_cast<size_t>(lz) * nt);
    hsh::ZernikePolarBatch(orders_.zernike, th.x.data(), nt, z.data(), nt);
    s.zer_h.assign(lz, 0.0);
    for (int n = 0; n <= orders_.zernike; ++n) {
      for (int l = n % 2; l <= n; l += 2) {
        const int k = hsh::ZernikeRadialIndex(n, l);
        double acc = 0;
        for (int j = 0; j < nt; ++j) acc += wsin[j] * z[k * nt + j] * g[l * nt + j];
        s.zer_h[k] = acc;
      }
    }
    // Slice fractions.
    double sum = 0;
    for (int n = 0; n <= orders_.hsh; ++n) {
      for (int m = 0; m <= n; ++m) sum += std::pow(Sm(m) * s.hsh_h[hsh::LegendreIndex(n, m)], 2);
      s.e_hsh.push_back(s.norm2 > 0 ? sum / s.norm2 : 1.0);
    }
    sum = 0;
    for (int n = 0; n <= orders_.zernike; ++n) {
      for (int l = n % 2; l <= n; l += 2) {
        sum += std::pow(Sm(l) * s.zer_h[hsh::ZernikeRadialIndex(n, l)], 2);
      }
      s.e_zer.push_back(s.norm2 > 0 ? sum / s.norm2 : 1.0);
    }
    return s;
  }

  // The projection P_N f at (theta_o, phi) from the slice moments.
  double ProjectHsh(const Slice& s, int order, double theta_o, double phi) const {
    double v = 0;
    for (int n = 0; n <= order; ++n) {
      for (int m = 0; m <= n; ++m) {
        // c_nm H_n^m with H_n^m = T_n^m s_m cos(m phi) (m >= 0).
        v += Sm(m) * s.hsh_h[hsh::LegendreIndex(n, m)] * hsh::HemisphericalLegendre(n, m, theta_o) *
             Sm(m) * std::cos(m * phi);
      }
    }
    return v;
  }
  double ProjectZernike(const Slice& s, int order, double theta_o, double phi) const {
    const int lz = hsh::ZernikeRadialCount(order);
    std::vector<double> z(lz);
    hsh::ZernikePolarBatch(order, &theta_o, 1, z.data(), 1);
    double v = 0;
    for (int n = 0; n <= order; ++n) {
      for (int l = n % 2; l <= n; l += 2) {
        const int k = hsh::ZernikeRadialIndex(n, l);
        v += Sm(l) * s.zer_h[k] * z[k] * Sm(l) * std::cos(l * phi);
      }
    }
    return v;
  }

  const Orders& orders() const { return orders_; }

 private:
  QuadratureConfig config_;
  Orders orders_;
  Rule phi_;
  std::vector<double> cos_;
};

struct Study {
  std::vector<double> theta_i;                    // incidence nodes
  std::vector<std::vector<double>> e_hsh, e_zer;  // [node][N]
  std::vector<double> e_hsh_ng, e_hsh_g, e_zer_ng, e_zer_g;  // averages [N]
  std::vector<double> E_hsh, E_zer;               // captured energy [N]
  double asym_hsh = 0, asym_zer = 0;  // ||M - M^T|| / ||M|| (reciprocity of the quadrature)
};

// One family's 4D moment matrices M^m (m = 0..order), accumulated over theta_i.
class Moments {
 public:
  // count(n, l) is valid when radial index exists; `index` maps (n, m) -> row.
  Moments(int order, bool zernike) : order_(order), zernike_(zernike) {
    m_.assign(order + 1, std::vector<double>((order + 1) * (order + 1), 0.0));
  }
  bool Valid(int n, int m) const { return m <= n && (!zernike_ || (n - m) % 2 == 0); }
  // Adds weight * Y_n^m(theta_i) h^m_p(theta_i) for all valid (n, m), (p, m).
  void Add(double weight, const std::vector<double>& y_at_i, const std::vector<double>& h) {
    for (int m = 0; m <= order_; ++m) {
      for (int n = m; n <= order_; ++n) {
        if (!Valid(n, m)) continue;
        const double yn = weight * y_at_i[Index(n, m)];
        for (int p = m; p <= order_; ++p) {
          if (Valid(p, m)) m_[m][n * (order_ + 1) + p] += yn * h[Index(p, m)];
        }
      }
    }
  }
  int Index(int n, int m) const {
    return zernike_ ? hsh::ZernikeRadialIndex(n, m) : hsh::LegendreIndex(n, m);
  }
  // E_N for N = 0..order and the relative asymmetry of M.
  std::vector<double> Energies(double* asym) const {
    std::vector<double> by_order(order_ + 1, 0.0);
    double d2 = 0, n2 = 0;
    for (int m = 0; m <= order_; ++m) {
      for (int n = m; n <= order_; ++n) {
        if (!Valid(n, m)) continue;
        for (int p = n; p <= order_; ++p) {
          if (!Valid(p, m)) continue;
          const double a = m_[m][n * (order_ + 1) + p], b = m_[m][p * (order_ + 1) + n];
          const double c = Sm(m) * (a + b) / std::sqrt(2.0 + (n == p ? 2.0 : 0.0));
          by_order[p] += c * c;  // order max(n, p) = p
          d2 += (a - b) * (a - b);
          n2 += a * a + b * b;
        }
      }
    }
    *asym = n2 > 0 ? std::sqrt(d2 / n2) : 0.0;
    for (int n = 1; n <= order_; ++n) by_order[n] += by_order[n - 1];
    return by_order;
  }
  // Number of isotropic reciprocal functions of order <= N.
  int Count(int order) const {
    int c = 0;
    for (int m = 0; m <= order; ++m) {
      for (int n = m; n <= order; ++n) {
        for (int p = n; p <= order; ++p) c += Valid(n, m) && Valid(p, m);
      }
    }
    return c;
  }

 private:
  int order_;
  bool zernike_;
  std::vector<std::vector<double>> m_;
};

Study RunStudy(const IsoBrdf& f, const QuadratureConfig& c, const Orders& o) {
  SliceEngine engine(c, o);
  const Rule ti = IncidenceRule(c);
  Study st;
  Moments mh(o.hsh, false), mz(o.zernike, true);
  std::vector<double> th_y(hsh::LegendreCount(o.hsh)), z_y(hsh::ZernikeRadialCount(o.zernike));
  st.e_hsh_ng.assign(o.hsh + 1, 0.0);
  st.e_hsh_g.assign(o.hsh + 1, 0.0);
  st.e_zer_ng.assign(o.zernike + 1, 0.0);
  st.e_zer_g.assign(o.zernike + 1, 0.0);
  double w_ng = 0, w_g = 0;
  for (int i = 0; i < ti.size(); ++i) {
    const double t = ti.x[i], w = ti.w[i] * std::sin(t);
    const Slice s = engine.Compute(f, t);
    st.theta_i.push_back(t);
    st.e_hsh.push_back(s.e_hsh);
    st.e_zer.push_back(s.e_zer);
    const bool grazing = t > hsh::kGrazingTheta;
    (grazing ? w_g : w_ng) += w;
    for (int n = 0; n <= o.hsh; ++n) (grazing ? st.e_hsh_g : st.e_hsh_ng)[n] += w * s.e_hsh[n];
    for (int n = 0; n <= o.zernike; ++n) (grazing ? st.e_zer_g : st.e_zer_ng)[n] += w * s.e_zer[n];
    hsh::HemisphericalLegendreBatch(o.hsh, &t, 1, th_y.data(), 1);
    hsh::ZernikePolarBatch(o.zernike, &t, 1, z_y.data(), 1);
    mh.Add(2 * kPi * w, th_y, s.hsh_h);
    mz.Add(2 * kPi * w, z_y, s.zer_h);
  }
  for (auto& v : st.e_hsh_ng) v /= w_ng;
  for (auto& v : st.e_zer_ng) v /= w_ng;
  for (auto& v : st.e_hsh_g) v /= w_g;
  for (auto& v : st.e_zer_g) v /= w_g;
  st.E_hsh = mh.Energies(&st.asym_hsh);
  st.E_zer = mz.Energies(&st.asym_zer);
  return st;
}

// ------------------------------------------------------------------- JSON

std::string Num(double v) {
  if (!std::isfinite(v)) return "null";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}
std::string Arr(const std::vector<double>& v) {
  std::string s = "[";
  for (size_t k = 0; k < v.size(); ++k) s += (k ? "," : "") + Num(v[k]);
  return s + "]";
}
std::string Arr2(const std::vector<std::vector<double>>& v) {
  std::string s = "[";
  for (size_t k = 0; k < v.size(); ++k) s += (k ? "," : "") + Arr(v[k]);
  return s + "]";
}
std::string Params(const hshfit::BrdfParameters& p) {
  std::string s = "{";
  bool first = true;
  for (const auto& kv : p) {
    s += (first ? "\"" : ",\"") + kv.first + "\":" + Num(kv.second);
    first = false;
  }
  return s + "}";
}

std::string StudyJson(const Study& st, bool per_incidence) {
  std::ostringstream o;
  o << "\"e_hsh_ng\":" << Arr(st.e_hsh_ng) << ",\"e_hsh_g\":" << Arr(st.e_hsh_g)
    << ",\"e_zer_ng\":" << Arr(st.e_zer_ng) << ",\"e_zer_g\":" << Arr(st.e_zer_g)
    << ",\"E_hsh\":" << Arr(st.E_hsh) << ",\"E_zer\":" << Arr(st.E_zer)
    << ",\"asym_hsh\":" << Num(st.asym_hsh) << ",\"asym_zer\":" << Num(st.asym_zer);
  if (per_incidence) {
    o << ",\"theta_i\":" << Arr(st.theta_i) << ",\"e_hsh\":" << Arr2(st.e_hsh)
      << ",\"e_zer\":" << Arr2(st.e_zer);
  }
  return o.str();
}

double MaxAbsDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (size_t k = 0; k < std::min(a.size(), b.size()); ++k) d = std::max(d, std::abs(a[k] - b[k]));
  return d;
}
double MaxRelDiff(const std::vector<double>& a, const std::vector<double>& b) {
  double d = 0;
  for (size_t k = 0; k < std::min(a.size(), b.size()); ++k) {
    d = std::max(d, std::abs(a[k] - b[k]) / std::max(std::abs(b[k]), 1e-300));
  }
  return d;
}

// Quadrature errors of one BRDF: inner (theta_o, phi) and outer (theta_i)
// rules doubled separately.
std::string DoublingJson(const std::string& name, const IsoBrdf& f, const Study& base,
                         const QuadratureConfig& c, const Orders& o) {
  QuadratureConfig ci = c, co = c;
  ci.level *= 2;
  co.level_outer *= 2;
  const Study si = RunStudy(f, ci, o), so = RunStudy(f, co, o);
  double de_node = 0;  // same theta_i nodes: largest change of any e_N(theta_i)
  for (size_t i = 0; i < base.e_hsh.size(); ++i) {
    de_node = std::max(de_node, MaxAbsDiff(base.e_hsh[i], si.e_hsh[i]));
    de_node = std::max(de_node, MaxAbsDiff(base.e_zer[i], si.e_zer[i]));
  }
  auto avg_diff = [&](const Study& s) {
    return std::max({MaxAbsDiff(base.e_hsh_ng, s.e_hsh_ng), MaxAbsDiff(base.e_hsh_g, s.e_hsh_g),
                     MaxAbsDiff(base.e_zer_ng, s.e_zer_ng), MaxAbsDiff(base.e_zer_g, s.e_zer_g)});
  };
  auto energy_diff = [&](const Study& s) {
    return std::max(MaxRelDiff(s.E_hsh, base.E_hsh), MaxRelDiff(s.E_zer, base.E_zer));
  };
  std::ostringstream out;
  out << "{\"name\":\"" << name << "\",\"inner_de_node\":" << Num(de_node)
      << ",\"inner_de_avg\":" << Num(avg_diff(si)) << ",\"outer_de_avg\":" << Num(avg_diff(so))
      << ",\"inner_rel_dE\":" << Num(energy_diff(si)) << ",\"outer_rel_dE\":" << Num(energy_diff(so))
      << "}";
  return out.str();
}

// ----------------------------------------------------------------- checks

// Discrete orthonormality of the theta_o and phi rules for the single
// functions (what makes e_N <= 1 and monotone hold on the nodes).
double OrthonormalityError(const QuadratureConfig& c, const Orders& o, double theta_i) {
  const Rule th = OutgoingThetaRule(theta_i, c);
  const int nt = th.size();
  std::vector<double> t(static_cast<size_t>(hsh::LegendreCount(o.hsh)) * nt);
  hsh::HemisphericalLegendreBatch(o.hsh, th.x.data(), nt, t.data(), nt);
  std::vector<double> z(static_cast<size_t>(hsh::ZernikeRadialCount(o.zernike)) * nt);
  hsh::ZernikePolarBatch(o.zernike, th.x.data(), nt, z.data(), nt);
  double err = 0;
  // 2 pi int Y_n^m Y_p^m sin = delta_np.
  for (int m = 0; m <= o.hsh; ++m) {
    for (int n = m; n <= o.hsh; ++n) {
      for (int p = n; p <= o.hsh; ++p) {
        double acc = 0;
        for (int j = 0; j < nt; ++j) {
          acc += th.w[j] * std::sin(th.x[j]) * t[hsh::LegendreIndex(n, m) * nt + j] *
                 t[hsh::LegendreIndex(p, m) * nt + j];
        }
        err = std::max(err, std::abs(2 * kPi * acc - (n == p ? 1.0 : 0.0)));
      }
    }
  }
  for (int l = 0; l <= o.zernike; ++l) {
    for (int n = l; n <= o.zernike; n += 2) {
      for (int p = n; p <= o.zernike; p += 2) {
        double acc = 0;
        for (int j = 0; j < nt; ++j) {
          acc += th.w[j] * std::sin(th.x[j]) * z[hsh::ZernikeRadialIndex(n, l) * nt + j] *
                 z[hsh::ZernikeRadialIndex(p, l) * nt + j];
        }
        err = std::max(err, std::abs(2 * kPi * acc - (n == p ? 1.0 : 0.0)));
      }
    }
  }
  // phi: (1/pi) int_0^{2 pi} cos(m phi) cos(m' phi) = delta (m, m' > 0).
  const Rule ph = AzimuthRule(c);
  for (int m = 0; m <= o.m_max(); ++m) {
    for (int mp = m; mp <= o.m_max(); ++mp) {
      double acc = 0;
      for (int k = 0; k < ph.size(); ++k) acc += 2 * ph.w[k] * std::cos(m * ph.x[k]) * std::cos(mp * ph.x[k]);
      const double want = m != mp ? 0.0 : (m == 0 ? 2 * kPi : kPi);
      err = std::max(err, std::abs(acc - want) / kPi);
    }
  }
  return err;
}

// Known answer: f = sum_j a_j B_j for the isotropic basis of `family` at
// order `order` (random a_j): E_N must equal sum_{order(j) <= N} a_j^2 and
// the slice fraction of that family must be 1 at order >= `order`.
std::string KnownAnswerJson(hsh::Family family, int order, const QuadratureConfig& c,
                            const Orders& o) {
  std::shared_ptr<hsh::Basis> basis = hsh::MakeBasis(family, order);
  hshfit::Rng rng(7);
  Eigen::VectorXd a(basis->size());
  for (int j = 0; j < basis->size(); ++j) a[j] = rng.Normal();
  IsoBrdf f = [basis, a](double ti, double to, double phi) {
    hsh::DirectionPairs x(1);
    x.set(0, {ti, 0.0}, {to, phi});
    return (basis->Evaluate(x) * a)(0);
  };
  const Study st = RunStudy(f, c, o);
  const bool zer = family == hsh::Family::kZernikeIso;
  const std::vector<double>& E = zer ? st.E_zer : st.E_hsh;
  double err = 0, want_total = 0;
  for (int n = 0; n <= std::min<int>(E.size() - 1, 2 * order); ++n) {
    double want = 0;
    for (int j = 0; j < basis->size(); ++j) {
      if (basis->index()[j].order() <= n) want += a[j] * a[j];
    }
    want_total = want;
    err = std::max(err, std::abs(E[n] - want) / want);
  }
  double slice_err = 0;
  for (const auto& e : zer ? st.e_zer : st.e_hsh) {
    for (size_t n = order; n < e.size(); ++n) slice_err = std::max(slice_err, std::abs(e[n] - 1));
  }
  // Also the function count of the family at each order.
  Moments counter(order, zer);
  const bool counts_ok = counter.Count(order) == hsh::BasisSize(family, order);
  std::ostringstream out;
  out << "{\"family\":\"" << hsh::ToString(family) << "\",\"order\":" << order
      << ",\"energy\":" << Num(want_total) << ",\"max_rel_err_E\":" << Num(err)
      << ",\"max_err_slice\":" << Num(slice_err) << ",\"counts_ok\":" << (counts_ok ? "true" : "false")
      << "}";
  return out.str();
}

// --------------------------------------------------------------------- main

struct Case {
  std::string group, name;
  hshfit::BrdfModel model;
  hshfit::BrdfParameters params;
};

int Usage() {
  std::cerr << "usage: paper_study [--quick] [--skin-count N] [--seed S] [--level L]\n";
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  bool quick = false;
  int skin_count = 64;
  std::uint64_t seed = 2004;
  QuadratureConfig config;
  for (int k = 1; k < argc; ++k) {
    const std::string a = argv[k];
    auto next = [&]() -> const char* { return k + 1 < argc ? argv[++k] : nullptr; };
    if (a == "--quick") {
      quick = true;
    } else if (a == "--skin-count") {
      const char* v = next();
      if (!v) return Usage();
      skin_count = std::atoi(v);
    } else if (a == "--seed") {
      const char* v = next();
      if (!v) return Usage();
      seed = std::strtoull(v, nullptr, 10);
    } else if (a == "--level") {
      const char* v = next();
      if (!v) return Usage();
      config.level = config.level_outer = std::atoi(v);
    } else {
      return Usage();
    }
  }
  Orders orders;
  if (quick) {
    orders.hsh = 8;
    orders.zernike = 12;
    config.q = 12;
    config.uniform_panels = 8;
    config.peak_grading = 4;
    config.horizon_grading = 3;
    skin_count = 3;
  }
  try {
    using hshfit::BrdfModel;
    std::vector<Case> cases;
    const std::vector<double> sigmas = quick ? std::vector<double>{0.0, 0.5}
                                             : std::vector<double>{0.0, 0.25, 0.5, 0.75, 1.0};
    for (double s : sigmas) {
      cases.push_back({"oren-nayar", "oren-nayar sigma=" + Num(s), BrdfModel::kOrenNayar,
                       {{"rho", 1.0}, {"sigma", s}}});
    }
    cases.push_back({"skin-means", "cook-torrance skin means", BrdfModel::kCookTorrance, {}});
    cases.push_back({"sharp", "cook-torrance rho_s=0.458 m=0.125", BrdfModel::kCookTorrance,
                     {{"rho_s", 0.458}, {"m", 0.125}}});
    const auto skin = hshfit::SampleSkinParameters(skin_count, seed);
    for (size_t k = 0; k < skin.size(); ++k) {
      cases.push_back({"skin", "skin draw " + std::to_string(k), BrdfModel::kCookTorrance, skin[k]});
    }
    if (!quick) {
      for (double m : {0.05, 0.075, 0.1, 0.15, 0.2, 0.3032, 0.4, 0.5, 0.6}) {
        cases.push_back({"sweep-m", "cook-torrance m=" + Num(m), BrdfModel::kCookTorrance,
                         {{"m", m}}});
      }
      for (double r : {0.0, 0.1, 0.2, 0.3753, 0.5, 0.7, 0.9, 1.0}) {
        cases.push_back({"sweep-rho_s", "cook-torrance rho_s=" + Num(r), BrdfModel::kCookTorrance,
                         {{"rho_s", r}}});
      }
      for (double r : {0.0, 0.1, 0.2, 0.3753, 0.5, 0.7, 0.9, 1.0}) {
        cases.push_back({"sweep-rho_s-sharp", "cook-torrance m=0.125 rho_s=" + Num(r),
                         BrdfModel::kCookTorrance, {{"rho_s", r}, {"m", 0.125}}});
      }
    }
    std::cout << "{\"quick\":" << (quick ? "true" : "false") << ",\"seed\":" << seed
              << ",\"skin_count\":" << skin_count << ",\"config\":{\"q\":" << config.q
              << ",\"level\":" << config.level << ",\"uniform_panels\":" << config.uniform_panels
              << ",\"peak_grading\":" << config.peak_grading
              << ",\"horizon_grading\":" << config.horizon_grading
              << ",\"n_theta_i\":" << IncidenceRule(config).size()
              << ",\"n_phi\":" << AzimuthRule(config).size()
              << ",\"n_theta_o_at_60deg\":" << OutgoingThetaRule(60 * kDeg, config).size()
              << "},\"orders\":{\"hsh\":" << orders.hsh << ",\"zernike\":" << orders.zernike << "}";
    // Counts.
    {
      std::vector<double> sh, sz, ih, iz;
      for (int n = 0; n <= orders.hsh; ++n) {
        sh.push_back(hsh::HshCount(n));
        ih.push_back(hsh::BasisSize(hsh::Family::kIsotropicHsh, n));
      }
      for (int n = 0; n <= orders.zernike; ++n) {
        sz.push_back((n + 1) * (n + 2) / 2);  // sum_{n' <= n} (n' + 1) functions Z Phi_l
        iz.push_back(hsh::BasisSize(hsh::Family::kZernikeIso, n));
      }
      std::cout << ",\"counts\":{\"slice_hsh\":" << Arr(sh) << ",\"slice_zer\":" << Arr(sz)
                << ",\"iso_hsh\":" << Arr(ih) << ",\"iso_zer\":" << Arr(iz) << "}";
    }
    // Checks.
    std::cout << ",\"checks\":{\"orthonormality_err\":"
              << Num(std::max({OrthonormalityError(config, orders, 0.1),
                               OrthonormalityError(config, orders, 60 * kDeg),
                               OrthonormalityError(config, orders, 89.9 * kDeg)}));
    {
      // Known answers: polynomial functions of low order, so a small rule is
      // exact to rounding (10 nodes on panels of pi/16 in theta and pi/8 in phi).
      QuadratureConfig kc;
      kc.q = 10;
      kc.uniform_panels = 8;
      kc.peak_grading = 0;
      kc.horizon_grading = 1;
      Orders ko{4, 6};
      std::cout << ",\"known_answer\":[" << KnownAnswerJson(hsh::Family::kIsotropicHsh, 3, kc, ko)
                << "," << KnownAnswerJson(hsh::Family::kZernikeIso, 4, kc, ko) << "]";
    }
    // One slice for an independent reference (tools/paper_study.py recomputes
    // it with scipy's lpmv and the factorial Zernike sum): Oren-Nayar
    // sigma 0.5, theta_i = 30 degrees.
    {
      std::shared_ptr<hshfit::AnalyticBrdf> on =
          hshfit::MakeAnalyticBrdf(BrdfModel::kOrenNayar, {{"rho", 1.0}, {"sigma", 0.5}});
      // The full-study rule in both modes (one slice is cheap).
      const Slice s = SliceEngine(QuadratureConfig{}, orders).Compute(FromAnalytic(on), 30 * kDeg);
      std::cout << ",\"reference_slice\":{\"model\":\"oren-nayar\",\"sigma\":0.5,\"theta_i_deg\":30"
                << ",\"e_hsh\":" << Arr(s.e_hsh) << ",\"e_zer\":" << Arr(s.e_zer) << "}";
    }
    std::cout << "}";
    // The studies.
    std::cout << ",\"brdfs\":[";
    std::vector<std::string> doubling;
    for (size_t k = 0; k < cases.size(); ++k) {
      const Case& cs = cases[k];
      std::shared_ptr<hshfit::AnalyticBrdf> brdf = hshfit::MakeAnalyticBrdf(cs.model, cs.params);
      const IsoBrdf f = FromAnalytic(brdf);
      const Study st = RunStudy(f, config, orders);
      const bool detail = cs.group != "skin" && cs.group.rfind("sweep", 0) != 0;
      std::cout << (k ? "," : "") << "\n{\"group\":\"" << cs.group << "\",\"name\":\"" << cs.name
                << "\",\"params\":" << Params(brdf->parameters()) << "," << StudyJson(st, detail)
                << "}";
      // Quadrature doubling (6x the cost of a study) on the hardest and the
      // representative cases: Oren-Nayar sigma 0.5 and 1, the skin means, the
      // sharp lobe, the first skin draw and the sharpest roughness swept.
      const bool check = (cs.group == "oren-nayar" && cs.params.at("sigma") >= 0.5) ||
                         cs.group == "skin-means" || cs.group == "sharp" || cs.name == "skin draw 0" ||
                         (cs.group == "sweep-m" && cs.params.at("m") <= 0.05);
      if (check) doubling.push_back(DoublingJson(cs.name, f, st, config, orders));
      std::cerr << "[" << k + 1 << "/" << cases.size() << "] " << cs.name << "\n";
    }
    std::cout << "]";
    std::cout << ",\"doubling\":[";
    for (size_t k = 0; k < doubling.size(); ++k) std::cout << (k ? "," : "") << "\n" << doubling[k];
    std::cout << "]";
    // Fig. 3: the in-plane slice at theta_i = 60 degrees, rho_s 0.458, m 0.125.
    {
      std::shared_ptr<hshfit::AnalyticBrdf> brdf =
          hshfit::MakeAnalyticBrdf(BrdfModel::kCookTorrance, {{"rho_s", 0.458}, {"m", 0.125}});
      const IsoBrdf f = FromAnalytic(brdf);
      SliceEngine engine(config, orders);
      const double ti = 60 * kDeg;
      const Slice s = engine.Compute(f, ti);
      std::vector<double> x, truth;
      const std::vector<int> hsh_orders = {2, 4, 8}, zer_orders = {2, 4, 8, 3, 6, 12};
      std::vector<std::vector<double>> ph(hsh_orders.size()), pz(zer_orders.size());
      const int n_pts = quick ? 61 : 361;
      for (int k = 0; k < n_pts; ++k) {
        // Signed theta_o in degrees: negative on phi_o = pi (the mirror side).
        const double deg = -90.0 + 180.0 * k / (n_pts - 1);
        const double to = std::abs(deg) * kDeg, phi = deg < 0 ? kPi : 0.0;
        x.push_back(deg);
        truth.push_back(f(ti, to, phi));
        for (size_t j = 0; j < hsh_orders.size(); ++j) {
          ph[j].push_back(engine.ProjectHsh(s, hsh_orders[j], to, phi));
        }
        for (size_t j = 0; j < zer_orders.size(); ++j) {
          if (zer_orders[j] <= orders.zernike) {
            pz[j].push_back(engine.ProjectZernike(s, zer_orders[j], to, phi));
          }
        }
      }
      std::cout << ",\n\"fig3\":{\"theta_i_deg\":60,\"params\":" << Params(brdf->parameters())
                << ",\"theta_o_signed_deg\":" << Arr(x) << ",\"truth\":" << Arr(truth)
                << ",\"e_hsh\":" << Arr(s.e_hsh) << ",\"e_zer\":" << Arr(s.e_zer) << ",\"hsh\":{";
      for (size_t j = 0; j < hsh_orders.size(); ++j) {
        std::cout << (j ? "," : "") << "\"" << hsh_orders[j] << "\":" << Arr(ph[j]);
      }
      std::cout << "},\"zernike\":{";
      bool first = true;
      for (size_t j = 0; j < zer_orders.size(); ++j) {
        if (zer_orders[j] > orders.zernike) continue;
        std::cout << (first ? "" : ",") << "\"" << zer_orders[j] << "\":" << Arr(pz[j]);
        first = false;
      }
      std::cout << "}}";
    }
    std::cout << "}\n";
  } catch (const std::exception& e) {
    std::cerr << "paper_study: " << e.what() << "\n";
    return 1;
  }
  return 0;
}
