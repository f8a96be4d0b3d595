#include "distributed_fit.h"

#include <algorithm>
#include <chrono>
#include <cstring>

#include "hsh/error.h"
#include "hshfit/measurement_file.h"
#include "hshfit/physical_checks.h"
#include "mpi_comm.h"

namespace hshfit::mpi {
namespace {

using Clock = std::chrono::steady_clock;
double Seconds(Clock::time_point a) { return std::chrono::duration<double>(Clock::now() - a).count(); }

// Largest of a local value over the ranks.
double MaxOverRanks(double v) {
  Eigen::MatrixXd m(1, 1);
  m(0, 0) = v;
  MaxToAll(&m);
  return m(0, 0);
}

// ne <- the sum of every rank's ne (G, B, yy and the sample count, packed
// into one vector so that one reduction carries them).
void SumNormalEquations(NormalEquations* ne) {
  if (ne->G.size() == 0) return;
  const Eigen::Index P = ne->G.rows(), C = ne->B.cols();
  Eigen::MatrixXd v(P * P + P * C + C + 1, 1);
  v.col(0) << Eigen::Map<const Eigen::VectorXd>(ne->G.data(), P * P), Eigen::Map<const Eigen::VectorXd>(ne->B.data(), P * C),
      ne->yy, double(ne->n_samples);
  SumToAll(&v);
  ne->G = Eigen::Map<const Eigen::MatrixXd>(v.data(), P, P);
  ne->B = Eigen::Map<const Eigen::MatrixXd>(v.data() + P * P, P, C);
  ne->yy = v.col(0).segment(P * P + P * C, C);
  ne->n_samples = static_cast<Eigen::Index>(v(v.rows() - 1, 0));
}

// Every rank's sums combined, on every rank (see the header).
void CombineAcrossRanks(FitSums* sums) {
  if (sums->solver == Solver::kTsqr) {
    const std::vector<Eigen::MatrixXd> R = GatherToRoot(sums->tsqr.R);
    Eigen::MatrixXd rows(1, 1);
    rows(0, 0) = double(sums->tsqr.n_rows);
    const std::vector<Eigen::MatrixXd> n = GatherToRoot(rows);
    if (Rank() == 0) {
      for (size_t r = 1; r < R.size(); ++r) {
        TsqrFactor other;
        other.R = R[r];
        other.n_columns = sums->tsqr.n_columns;
        other.n_rows = static_cast<Eigen::Index>(n[r](0, 0));
        TsqrCombine(&sums->tsqr, other);
      }
      rows(0, 0) = double(sums->tsqr.n_rows);
    }
    Broadcast(&sums->tsqr.R);
    Broadcast(&rows);
    sums->tsqr.n_rows = static_cast<Eigen::Index>(rows(0, 0));
    sums->ne.n_samples = sums->joint.n_samples = sums->tsqr.n_rows;
    return;
  }
  SumNormalEquations(&sums->ne);
  if (sums->complement) SumNormalEquations(&sums->joint);
}

// The residual sums over every rank's rows, on every rank.
ResidualSums SumResiduals(const ResidualSums& local) {
  const Eigen::Index C = local.rss.size();
  Eigen::MatrixXd sums(C, 6), maxima(C, 1);
  for (Eigen::Index c = 0; c < C; ++c) {
    const ErrorSums& e = local.errors[c];
    sums.row(c) << local.rss[c], e.d2, e.t2, e.rel2, double(e.n), double(e.n_positive);
    maxima(c, 0) = e.max_rel;
  }
  SumToAll(&sums);
  MaxToAll(&maxima);
  ResidualSums total;
  total.rss = sums.col(0);
  total.errors.resize(C);
  for (Eigen::Index c = 0; c < C; ++c) {
    ErrorSums& e = total.errors[c];
    e.d2 = sums(c, 1);
    e.t2 = sums(c, 2);
    e.rel2 = sums(c, 3);
    e.n = static_cast<Eigen::Index>(sums(c, 4));
    e.n_positive = static_cast<Eigen::Index>(sums(c, 5));
    e.max_rel = maxima(c, 0);
  }
  return total;
}

// This rank's coverage samples (global rows that are multiples of the
// stride), packed as bytes of doubles (theta_i, phi_i, theta_o, phi_o per row).
std::string CoverageBytes(const Measurements& local, Eigen::Index begin, Eigen::Index stride) {
  std::vector<double> v;
  for (Eigen::Index g = (begin + stride - 1) / stride * stride; g < begin + local.size(); g += stride) {
    const Eigen::Index s = g - begin;
    v.insert(v.end(), {local.x.theta_i[s], local.x.phi_i[s], local.x.theta_o[s], local.x.phi_o[s]});
  }
  return std::string(reinterpret_cast<const char*>(v.data()), v.size() * sizeof(double));
}

hsh::DirectionPairs CoverageFromBytes(const std::vector<std::string>& parts) {
  std::vector<double> v;
  for (const std::string& p : parts) {
    const size_t n = p.size() / sizeof(double);
    const size_t old = v.size();
    v.resize(old + n);
    std::memcpy(v.data() + old, p.data(), n * sizeof(double));
  }
  hsh::DirectionPairs x(static_cast<Eigen::Index>(v.size() / 4));
  for (Eigen::Index k = 0; k < x.size(); ++k) x.set(k, {v[4 * k], v[4 * k + 1]}, {v[4 * k + 2], v[4 * k + 3]});
  return x;
}

}  // namespace

FitReport DistributedFit(const std::string& path, const FitOptions& options, const std::string& channel,
                         DistributedFitTimes* times) {
  const auto t0 = Clock::now();
  Solver solver = Solver::kLlt;
  Eigen::Index S = 0, begin = 0, end = 0;
  Measurements local;
  Together([&] {
    if (const std::string why = options.Invalid(); !why.empty()) throw hsh::Error("fit options: " + why);
    if (options.lambda_rule == LambdaRule::kCv)
      throw hsh::Error("the cv lambda rule needs all samples in one process: use --lambda-rule gcv or --lambda");
    if (options.validate) throw hsh::Error("held-out validation needs all samples in one process");
    S = CountMeasurements(path);
    if (S < Size())
      throw hsh::Error(path + ": " + std::to_string(S) + " samples for " + std::to_string(Size()) +
                       " ranks: use fewer ranks");
    solver = FitSolver(options, S, true);
    // Contiguous shares as the worker threads of one process split rows.
    const Eigen::Index per = (S + Size() - 1) / Size();
    begin = std::min(S, Rank() * per);
    end = std::min(S, begin + per);
    if (begin >= end) throw hsh::Error(path + ": no rows for rank " + std::to_string(Rank()) + ": use fewer ranks");
    local = ReadMeasurements(path, begin, end);
    if (!channel.empty()) local = local.Channel(local.ChannelIndex(channel));
    if (options.use_sigma && local.sigma.cols() > 1 && local.n_channels() > 1)
      throw hsh::Error(path + ": per-channel sigmas need one fit per channel: use --channel NAME");
  });
  times->read_s = MaxOverRanks(Seconds(t0));

  const auto ta = Clock::now();
  FitSums sums;
  Together([&] { sums = AccumulateFitSums(local, options, solver); });
  times->accumulate_s = MaxOverRanks(Seconds(ta));
  const auto tc = Clock::now();
  CombineAcrossRanks(&sums);
  times->combine_s = MaxOverRanks(Seconds(tc));

  const bool weighted = FitRowWeights(local, options).size() > 0;
  FitReport rep;
  Together([&] {
    rep = SolveFitSums(sums, options, local.channels, weighted, [&](const Eigen::MatrixXd& c) {
      Eigen::MatrixXd coefficients = c;
      Broadcast(&coefficients);  // rank 0's, bit for bit
      return SumResiduals(FitResiduals(local, options, coefficients));
    });
  });
  rep.time_build_s = times->accumulate_s + times->combine_s;

  PhysicalCheck physics;
  if (options.physical_checks) {
    const double fmax = MaxOverRanks(local.BrdfValues().cwiseAbs().maxCoeff());
    const std::vector<std::string> parts = GatherToRoot(CoverageBytes(local, begin, CoverageStride(S)));
    Together([&] {
      if (Rank() == 0) physics = CheckPhysics(rep.model, CoverageFromBytes(parts), fmax);
    });
  }
  FinishFitReport(&rep, options, options.physical_checks ? &physics : nullptr, Seconds(t0));
  return rep;
}

}  // namespace hshfit::mpi
