// The csv-grid export (export_csv_grid.cpp): the grid read back equals
// PredictBrdf at its angles (17 significant digits round-trip exactly).
#include <gtest/gtest.h>

#include "export_test_util.h"
#include "hshfit/csv_table.h"
#include "hshfit/model_evaluation.h"
#include "hshfit/model_export.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::ChosenModel;
using testing::ScratchDir;

TEST(ExportCsvGrid, GridHoldsPredictionsAtItsAngles) {
  for (const bool isotropic : {true, false}) {
    ScratchDir dir;
    const Model m = isotropic ? ChosenModel(hsh::Family::kIsotropicHsh, 3, 2, 3)
                              : ChosenModel(hsh::Family::kHelmholtzHsh, 2, 1, 4);
    const int n_theta = 6, n_phi = 8;
    ExportOptions o;
    o.n_theta = n_theta;
    o.n_phi = n_phi;
    const ExportSummary s = ExportModel(m, ExportFormat::kCsvGrid, dir / "grid.csv", o);
    const CsvTable t = ReadCsvTable(dir / "grid.csv");
    const Eigen::Index rows = (isotropic ? 1 : n_phi) * (n_theta + 1) * (n_theta + 1) * n_phi;
    ASSERT_EQ(t.data.rows(), rows);
    EXPECT_EQ(s.n_values, rows * m.n_channels());
    hsh::DirectionPairs x(rows);
    x.theta_i = t.data.col(t.Column("theta_i"));
    x.phi_i = t.data.col(t.Column("phi_i"));
    x.theta_o = t.data.col(t.Column("theta_o"));
    x.phi_o = t.data.col(t.Column("phi_o"));
    // The grid: every theta in {0, ..., pi/2}, phi_o in [0, 2 pi).
    EXPECT_EQ(x.theta_o.maxCoeff(), hsh::kPi / 2);
    EXPECT_EQ(x.theta_i.minCoeff(), 0.0);
    EXPECT_NEAR(x.phi_o.maxCoeff(), 2 * hsh::kPi * (n_phi - 1) / n_phi, 1e-15);  // one rounding of the step
    EXPECT_EQ(x.phi_i.maxCoeff() > 0, !isotropic);
    const Eigen::MatrixXd f = PredictBrdf(m, x);
    for (int c = 0; c < m.n_channels(); ++c) {
      const Eigen::VectorXd got = t.data.col(t.Column(m.channels[c]));
      // 17 digits round-trip a double; the angles too, so f is the same to the last bit.
      EXPECT_EQ((got - f.col(c)).cwiseAbs().maxCoeff(), 0.0) << m.channels[c];
    }
  }
}

TEST(ExportCsvGrid, RefusesAnEmptyGrid) {
  ScratchDir dir;
  ExportOptions o;
  o.n_theta = 0;
  testing::ExpectError([&] { ExportModel(ChosenModel(hsh::Family::kIsotropicHsh, 1, 1, 1), ExportFormat::kCsvGrid, dir / "g.csv", o); },
                       {"n_theta >= 1"});
  EXPECT_EQ(dir.Entries(), 0);
}

}  // namespace
}  // namespace hshfit
