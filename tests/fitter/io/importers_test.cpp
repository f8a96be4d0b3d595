// Text importers (plain CSV, NIST PTFE, ALTA), CSV export and format
// detection, on the shared data sets and on small generated files.
#include "hshfit/importers.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstring>
#include <set>

#include "hshfit/measurement_file.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::ExpectError;
using testing::ScratchDir;

const std::string kPtfe = std::string(HSH_SHARED_DATA) + "/ptfe-nist/PTFE.data.csv";
const std::string kAlta = std::string(HSH_SHARED_DATA) + "/alta-retro/retro-3M-jaune.dat";
constexpr double kDeg = hsh::kPi / 180;
// Angles converted from degrees: the importer and the test round the same
// products differently by at most a couple of ulps of 2 pi.
constexpr double kAngleTol = 1e-14;

#define SKIP_WITHOUT(path) \
  if (!std::filesystem::exists(path)) GTEST_SKIP() << "shared data absent: " << (path)

TEST(ImportCsv, RadiansDegreesSigmaAndWrap) {
  ScratchDir dir;
  testing::WriteBytes(dir / "r.csv",
                      "# comment\n"
                      "theta_i, phi_i, theta_o, phi_o, R, G, sigma_R, sigma_G\n"
                      "0.1, -0.5, 0.2, 7.0, 1.5, -0.25, 0.1, 0.2\n"
                      "1.5707963267948966, 0, 0, 0, 2, 3, 0.3, 0.4\n");
  const Measurements m = ImportCsv(dir / "r.csv");
  ASSERT_EQ(m.size(), 2);
  EXPECT_EQ(m.channels, (std::vector<std::string>{"R", "G"}));
  EXPECT_DOUBLE_EQ(m.x.phi_i[0], 2 * hsh::kPi - 0.5);  // wrapped into [0, 2 pi)
  EXPECT_DOUBLE_EQ(m.x.phi_o[0], 7.0 - 2 * hsh::kPi);
  EXPECT_EQ(m.value(0, 1), -0.25);  // negative values are kept (noise)
  ASSERT_EQ(m.sigma.cols(), 2);
  EXPECT_EQ(m.sigma(1, 1), 0.4);

  testing::WriteBytes(dir / "d.csv", "theta_i,phi_i,theta_o,phi_o,value,sigma\n30,90,90,180,1,0.5\n");
  ImportOptions deg;
  deg.degrees = true;
  const Measurements d = ImportCsv(dir / "d.csv", deg);
  EXPECT_NEAR(d.x.theta_i[0], 30 * kDeg, kAngleTol);
  EXPECT_NEAR(d.x.phi_i[0], hsh::kPi / 2, kAngleTol);
  EXPECT_NEAR(d.x.theta_o[0], hsh::kPi / 2, kAngleTol);
  EXPECT_EQ(d.sigma.cols(), 1);
  ExpectError([&] { ImportCsv(dir / "d.csv"); }, {"d.csv:2", "theta_i = 30 rad", "--degrees"});
}

TEST(ImportCsv, ExportRoundTripIsBitIdentical) {
  ScratchDir dir;
  for (int sigma_cols : {0, 1, 2}) {
    const Measurements m = testing::SmallMeasurements(40, 2, sigma_cols, 11 + sigma_cols);
    ExportCsv(dir / "e.csv", m);
    EXPECT_NO_FATAL_FAILURE(testing::ExpectSameMeasurements(m, Import(dir / "e.csv")));
  }
}

TEST(ImportPtfe, SharedFileIs1824SamplesTimesFourWavelengths) {
  SKIP_WITHOUT(kPtfe);
  EXPECT_EQ(DetectFormat(kPtfe), InputFormat::kPtfe);
  const Measurements m = Import(kPtfe);
  ASSERT_EQ(m.size(), 1824);
  EXPECT_EQ(m.channels, (std::vector<std::string>{"351nm", "532nm", "633nm", "1064nm"}));
  // File line 2: 0.351,-0.001,0,80.0258,-156.038,2.62E-01: negative thetai
  // -> incidence at azimuth 180 deg; phir -156.038 wraps to 203.962 deg.
  EXPECT_NEAR(m.x.theta_i[0], 0.001 * kDeg, kAngleTol);
  EXPECT_NEAR(m.x.phi_i[0], hsh::kPi, kAngleTol);
  EXPECT_NEAR(m.x.theta_o[0], 80.0258 * kDeg, kAngleTol);
  EXPECT_NEAR(m.x.phi_o[0], (360 - 156.038) * kDeg, kAngleTol);
  EXPECT_EQ(m.value(0, 0), 0.262);
  // File line 1000: 0.351,-45,0,49.6034,-113.199,3.09E-01 (row 998).
  EXPECT_NEAR(m.x.theta_i[998], 45 * kDeg, kAngleTol);
  EXPECT_NEAR(m.x.phi_i[998], hsh::kPi, kAngleTol);
  EXPECT_NEAR(m.x.theta_o[998], 49.6034 * kDeg, kAngleTol);
  EXPECT_NEAR(m.x.phi_o[998], (360 - 113.199) * kDeg, kAngleTol);
  EXPECT_EQ(m.value(998, 0), 0.309);
  for (Eigen::Index s = 0; s < m.size(); ++s) ASSERT_LT(m.x.phi_o[s], 2 * hsh::kPi);
}

TEST(ImportPtfe, WavelengthsMustShareGeometries) {
  ScratchDir dir;
  const std::string head = "lambda,thetai,phi,thetar,phir,f_r11,m12\n";
  testing::WriteBytes(dir / "ok.csv", head + "0.5,-10,0,20,30,0.3,0\n0.5,10,0,-20,30,0.4,0\n"
                                             "1.2,10,0,-20,30,0.5,0\n1.2,-10,0,20,30,0.6,0\n");
  const Measurements m = ImportPtfe(dir / "ok.csv");
  EXPECT_EQ(m.channels, (std::vector<std::string>{"500nm", "1200nm"}));
  EXPECT_EQ(m.value(0, 1), 0.6);  // matched by geometry, not by row order
  EXPECT_NEAR(m.x.phi_o[1], 210 * kDeg, kAngleTol);  // thetar < 0: azimuth + 180 deg
  testing::WriteBytes(dir / "bad.csv", head + "0.5,-10,0,20,30,0.3,0\n0.5,10,0,-20,30,0.4,0\n"
                                              "1.2,10,0,-20,30,0.5,0\n1.2,-10,0,21,30,0.6,0\n");
  ExpectError([&] { ImportPtfe(dir / "bad.csv"); }, {"bad.csv:2", "missing at 1200nm"});
  testing::WriteBytes(dir / "count.csv", head + "0.5,-10,0,20,30,0.3,0\n1.2,-10,0,20,30,0.6,0\n"
                                                "1.2,-10,0,25,30,0.6,0\n");
  ExpectError([&] { ImportPtfe(dir / "count.csv"); }, {"1200nm has 2 geometries"});
}

TEST(ImportAlta, SharedRetroFileHasThreeIncidences) {
  SKIP_WITHOUT(kAlta);
  EXPECT_EQ(DetectFormat(kAlta), InputFormat::kAlta);
  ImportNotes notes;
  const Measurements m = Import(kAlta, InputFormat::kAuto, {}, &notes);
  // 7404 lines = 7 header lines + 7397 rows; the 86 rows at theta_v = 90 deg
  // (the rim of the measured disk) are skipped, see importers.h.
  EXPECT_EQ(m.size(), 7397 - 86);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("86 rows"), std::string::npos);
  std::set<double> incidences(m.x.theta_i.data(), m.x.theta_i.data() + m.size());
  EXPECT_EQ(incidences, (std::set<double>{hsh::kPi / 12, hsh::kPi / 6, hsh::kPi / 3}));
  EXPECT_EQ(m.x.phi_i.cwiseAbs().maxCoeff(), 0.0);
  // The 15-degree peak row: theta_v cos dphi = -0.263293918707095509,
  // theta_v sin dphi = 0.0175894212886176030, value 11.8869 (cosine factor).
  const double a = -0.26329391870709550893536743387813, b = 0.01758942128861760295643890117390;
  const double theta_o = std::hypot(a, b), phi_o = std::atan2(b, a);
  int found = 0;
  for (Eigen::Index s = 0; s < m.size(); ++s) {
    if (std::fabs(m.x.theta_o[s] - theta_o) < 1e-15 && std::fabs(m.x.phi_o[s] - phi_o) < 1e-15) {
      ++found;
      // Value / cos theta_v: same double operations as the importer.
      EXPECT_NEAR(m.value(s, 0), 11.8869 / std::cos(theta_o), 1e-12);
    }
  }
  EXPECT_EQ(found, 1);
}

TEST(ImportAlta, ParametrisationsAndOutputs) {
  ScratchDir dir;
  testing::WriteBytes(dir / "s.dat",
                      "#DIM 4 1\n#PARAM_IN SPHERICAL_TL_PL_TV_PV\n#PARAM_OUT INV_STERADIAN\n"
                      "0.5 -1 0.25 3 0.7\n");
  const Measurements s = ImportAlta(dir / "s.dat");
  EXPECT_EQ(s.x.phi_i[0], 2 * hsh::kPi - 1);
  EXPECT_EQ(s.value(0, 0), 0.7);
  testing::WriteBytes(dir / "t.dat",
                      "#DIM 3 3\n#PARAM_IN ISOTROPIC_TV_TL_DPHI\n#PARAM_OUT INV_STERADIAN_COSINE_FACTOR\n"
                      "#VS 0\n1.0 0.3 0.5  0.5 1 2\n");
  const Measurements t = ImportAlta(dir / "t.dat");
  EXPECT_EQ(t.channels, (std::vector<std::string>{"R", "G", "B"}));
  EXPECT_EQ(t.x.theta_o[0], 1.0);
  EXPECT_EQ(t.x.theta_i[0], 0.3);
  EXPECT_DOUBLE_EQ(t.value(0, 2), 2 / std::cos(1.0));
  testing::WriteBytes(dir / "r.dat",
                      "#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n#PARAM_OUT INV_STERADIAN\n0 0.4 1.0 0.5\n");
  const Measurements r = ImportAlta(dir / "r.dat");
  // theta_h = 0: u_i and u_o mirror each other about the normal.
  EXPECT_NEAR(r.x.theta_i[0], 0.4, 1e-15);  // one rotation of a unit vector: ~1 ulp
  EXPECT_NEAR(r.x.theta_o[0], 0.4, 1e-15);
  EXPECT_NEAR(std::fabs(r.x.phi_o[0] - r.x.phi_i[0]), hsh::kPi, 1e-14);
}

// One row per kind of bad text input: the specific message, naming the
// file and line.
TEST(Importers, EachBadInputGetsItsOwnMessage) {
  ScratchDir dir;
  struct Case {
    const char* name;
    std::string text;
    InputFormat format;
    std::vector<std::string> message;
  };
  const std::string h = "theta_i,phi_i,theta_o,phi_o,v\n";
  const std::string alta = "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n#PARAM_OUT INV_STERADIAN\n";
  const std::vector<Case> cases = {
      {"empty file", "", InputFormat::kCsv, {"empty file"}},
      {"header only", "theta_i,phi_i,theta_o,phi_o,v\n", InputFormat::kCsv, {"no data rows"}},
      {"missing column", "theta_i,phi_i,theta_o,v\n0,0,0,1\n", InputFormat::kCsv, {"missing column 'phi_o'"}},
      {"no value column", "theta_i,phi_i,theta_o,phi_o\n0,0,0,1\n", InputFormat::kCsv, {"no value column"}},
      {"non-numeric", "theta_i,phi_i,theta_o,phi_o,v\n0,0,zero,0,1\n", InputFormat::kCsv, {":2", "'zero' is not a number"}},
      {"NaN value", "theta_i,phi_i,theta_o,phi_o,v\n0,0,0,0,1\n0,0,0,0,nan\n", InputFormat::kCsv, {":3", "v is not finite"}},
      {"inf angle", "theta_i,phi_i,theta_o,phi_o,v\ninf,0,0,0,1\n", InputFormat::kCsv, {":2", "theta_i is not finite"}},
      {"theta > 90 deg", "theta_i,phi_i,theta_o,phi_o,v\n0,0,1.6,0,1\n", InputFormat::kCsv, {":2", "theta_o = 1.6 rad"}},
      {"negative theta", "theta_i,phi_i,theta_o,phi_o,v\n-0.2,0,1,0,1\n", InputFormat::kCsv, {":2", "theta_i = -0.2"}},
      {"negative sigma", "theta_i,phi_i,theta_o,phi_o,v,sigma\n0,0,0,0,1,-0.1\n", InputFormat::kCsv, {":2", "sigma must be > 0"}},
      {"partial sigma", "theta_i,phi_i,theta_o,phi_o,a,b,sigma_a\n0,0,0,0,1,1,1\n", InputFormat::kCsv, {"1 of 2 channels"}},
      {"field count", "theta_i,phi_i,theta_o,phi_o,v\n0,0,0,0\n", InputFormat::kCsv, {":2", "4 fields"}},
      {"ptfe missing column", "lambda,thetai,phi,thetar,f_r11\n0.5,0,0,0,1\n", InputFormat::kPtfe, {"missing column 'phir'"}},
      {"ptfe theta > 90", "lambda,thetai,phi,thetar,phir,f_r11\n0.5,-95,0,0,0,1\n", InputFormat::kPtfe, {":2", "thetai = 95 deg"}},
      {"ptfe bad lambda", "lambda,thetai,phi,thetar,phir,f_r11\n-0.5,0,0,0,0,1\n", InputFormat::kPtfe, {":2", "lambda must be > 0"}},
      {"alta no header", "0.1 0.2 0.3 1\n", InputFormat::kAlta, {":1", "before the #DIM"}},
      {"alta unsupported input", "#DIM 3 1\n#PARAM_IN CARTESIAN\n#PARAM_OUT INV_STERADIAN\n1 2 3 4\n", InputFormat::kAlta,
       {":4", "#PARAM_IN CARTESIAN is not supported"}},
      {"alta unsupported output", "#DIM 3 1\n#PARAM_IN RUSIN_TH_TD_PD\n#PARAM_OUT RGB_CURVE\n1 2 3 4\n", InputFormat::kAlta,
       {"#PARAM_OUT RGB_CURVE"}},
      {"alta dim mismatch", "#DIM 4 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n#PARAM_OUT INV_STERADIAN\n1 2 3 4 5\n", InputFormat::kAlta,
       {"#DIM gives 4 inputs"}},
      {"alta field count", alta + "0.1 0.2 1\n", InputFormat::kAlta, {":4", "3 fields"}},
      {"alta non-numeric", alta + "0.1 x 0.3 1\n", InputFormat::kAlta, {":4", "'x' is not a number"}},
      {"alta NaN", alta + "0.1 0.2 0.3 nan\n", InputFormat::kAlta, {":4", "not finite"}},
      {"alta theta_v > 90 deg", alta + "0.1 1.6 0.3 1\n", InputFormat::kAlta, {":4", "theta_v = 1.62"}},
      {"alta theta_l < 0", alta + "-0.1 0.2 0.3 1\n", InputFormat::kAlta, {":4", "theta_l = -0.1"}},
      {"alta VS", "#DIM 3 1\n#VS 2\n", InputFormat::kAlta, {":2", "#VS"}},
      {"alta empty", "", InputFormat::kAlta, {"no #DIM or #PARAM_IN header"}},
      {"merl empty", "", InputFormat::kMerl, {"truncated MERL file"}},
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const std::string path = dir / ("case" + std::to_string(k));
    testing::WriteBytes(path, c.text);
    EXPECT_NO_FATAL_FAILURE(testing::ExpectErrorAt([&] { Import(path, c.format); }, path, c.message, c.name));
  }
}

TEST(Importers, FormatNamesAndDetection) {
  for (auto f : {InputFormat::kAuto, InputFormat::kHdf5, InputFormat::kCsv, InputFormat::kPtfe,
                 InputFormat::kAlta, InputFormat::kMerl})
    EXPECT_EQ(InputFormatFromString(ToString(f)), f);
  ExpectError([] { InputFormatFromString("xls"); }, {"unknown input format 'xls'", "alta"});
  ScratchDir dir;
  testing::WriteBytes(dir / "a", "# x\n#DIM 3 1\n");
  testing::WriteBytes(dir / "p", "lambda,thetai,phi\n");
  testing::WriteBytes(dir / "c", "theta_i,phi_i\n");
  WriteMeasurements(dir / "h", testing::SmallMeasurements(3, 1, 0, 3));
  EXPECT_EQ(DetectFormat(dir / "a"), InputFormat::kAlta);
  EXPECT_EQ(DetectFormat(dir / "p"), InputFormat::kPtfe);
  EXPECT_EQ(DetectFormat(dir / "c"), InputFormat::kCsv);
  EXPECT_EQ(DetectFormat(dir / "h"), InputFormat::kHdf5);
  ExpectError([&] { DetectFormat(dir / "none"); }, {"cannot open"});
}


// Real ALTA files omit #PARAM_OUT (and sometimes #DIM): read them, with the
// assumption stated in one warning and in the source, or the quantity given.
TEST(ImportAlta, BadInputOptionalHeaderLinesMissing) {
  ScratchDir dir;
  const std::string rows = "0.1 0.5 0 1\n0.4 0 0.3 2\n";
  testing::WriteBytes(dir / "a.dat", "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n" + rows);
  ImportNotes notes;
  const Measurements brdf = ImportAlta(dir / "a.dat", &notes);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_EQ(notes[0].rfind(std::string(kImportWarning) + dir / "a.dat" + ": no #PARAM_OUT line", 0), 0u) << notes[0];
  EXPECT_NE(brdf.source.find("assumed to be the BRDF"), std::string::npos) << brdf.source;
  EXPECT_EQ(brdf.value(0, 0), 1.0);
  ImportOptions cos;
  cos.quantity = Quantity::kBrdfCos;
  notes.clear();
  const Measurements c = ImportAlta(dir / "a.dat", &notes, cos);
  EXPECT_TRUE(notes.empty()) << "told: no warning";
  EXPECT_EQ(c.quantity, Quantity::kBrdf);  // stored as the BRDF, as for INV_STERADIAN_COSINE_FACTOR
  EXPECT_NEAR(c.value(0, 0), 1 / std::cos(0.5), 1e-15);  // one division: ~1 ulp
  EXPECT_NE(c.source.find("values are brdf_cos (INV_STERADIAN_COSINE_FACTOR) as given"), std::string::npos);
  // The quantity overrides a #PARAM_OUT line, and says so.
  testing::WriteBytes(dir / "o.dat",
                      "#DIM 3 1\n#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n#PARAM_OUT INV_STERADIAN\n" + rows);
  notes.clear();
  EXPECT_NEAR(ImportAlta(dir / "o.dat", &notes, cos).value(0, 0), 1 / std::cos(0.5), 1e-15);  // as above
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("#PARAM_OUT INV_STERADIAN overridden"), std::string::npos) << notes[0];
  // No #DIM: inputs from #PARAM_IN, outputs from the first row; detected as ALTA.
  testing::WriteBytes(dir / "n.dat", "#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n#PARAM_OUT INV_STERADIAN\n0.1 0.5 0 1 2 3\n");
  EXPECT_EQ(DetectFormat(dir / "n.dat"), InputFormat::kAlta);
  notes.clear();
  const Measurements n = Import(dir / "n.dat", InputFormat::kAuto, {}, &notes);
  EXPECT_EQ(n.channels, (std::vector<std::string>{"R", "G", "B"}));
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("no #DIM line: 3 inputs"), std::string::npos) << notes[0];
  testing::WriteBytes(dir / "short.dat", "#PARAM_IN ISOTROPIC_TL_TV_PROJ_DPHI\n0.1 0.5 0\n");
  EXPECT_NO_FATAL_FAILURE(testing::ExpectErrorAt([&] { ImportAlta(dir / "short.dat"); }, dir / "short.dat",
                                                 {":2", "no #DIM line, and 3 fields"}, "short"));
}

// Inputs that used to hang, be misread or get a misleading message.
TEST(Importers, BadInputLookalikesAndMisleadingFiles) {
  ScratchDir dir;
  const std::string h = "theta_i,phi_i,theta_o,phi_o,v\n";
  struct Case {
    const char* name;
    std::string text;
    InputFormat format;
    std::vector<std::string> message;
  };
  std::string merl(12 + 64, '\0');
  const std::int32_t dims[3] = {90, 90, 180};
  std::memcpy(merl.data(), dims, 12);
  std::string binary;
  for (int k = 0; k < 2000; ++k) binary += static_cast<char>((k * 7919 + 13) % 256);
  const std::vector<Case> cases = {
      {"duplicate column", "theta_i,phi_i,theta_o,phi_o,v,v\n0,0,0,0,1,1\n", InputFormat::kCsv,
       {":1", "column 'v' appears twice in the header (columns 5 and 6)"}},
      {"huge azimuth", h + "0.1,0,0.2,-2e7,1\n", InputFormat::kCsv, {":2", "phi_o = -2e+07 rad is too large"}},
      {"huge PTFE azimuth", "lambda,thetai,phi,thetar,phir,f_r11\n0.5,10,1e300,20,0,1\n", InputFormat::kPtfe,
       {":2", "phi = 1e+300 deg is too large"}},
      {"huge ALTA azimuth", "#DIM 3 1\n#PARAM_IN ISOTROPIC_TV_TL_DPHI\n#PARAM_OUT INV_STERADIAN\n0.1 0.2 1e300 1\n",
       InputFormat::kAlta, {":4", "phi_v = 1e+300 rad"}},
      {"MERL header, wrong size", merl, InputFormat::kAuto, {"MERL header (90 x 90 x 180) but has 76 bytes"}},
      {"binary", binary, InputFormat::kAuto, {"binary data, but no HDF5 signature and no MERL header"}},
      {"long field capped", h + "0.1,0,0.2,0," + std::string(5000, 'x') + "\n", InputFormat::kCsv,
       {":2", "'xxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxxx... (5000 bytes)' is not a number"}},
      {"binary field shown as ?", h + "0.1,0,0.2,0,\x01\x02\n", InputFormat::kCsv, {":2", "'??' is not a number"}},
  };
  for (size_t k = 0; k < cases.size(); ++k) {
    const Case& c = cases[k];
    const std::string path = dir / ("case" + std::to_string(k));
    testing::WriteBytes(path, c.text);
    EXPECT_NO_FATAL_FAILURE(testing::ExpectErrorAt([&] { Import(path, c.format); }, path, c.message, c.name));
  }
  // A directory is a directory, not an empty file.
  std::filesystem::create_directory(dir / "sub");
  EXPECT_NO_FATAL_FAILURE(
      testing::ExpectErrorAt([&] { Import(dir / "sub"); }, dir / "sub", {"is a directory"}, "directory"));
  EXPECT_NO_FATAL_FAILURE(testing::ExpectErrorAt([&] { ImportCsv(dir / "sub"); }, dir / "sub", {"is a directory"},
                                                 "directory as csv"));
  // A UTF-8 byte order mark is no part of the first column's name.
  testing::WriteBytes(dir / "bom.csv", "\xEF\xBB\xBF" + h + "0.1,0,0.2,0,1\n");
  EXPECT_EQ(ImportCsv(dir / "bom.csv").size(), 1);
  testing::WriteBytes(dir / "bom.ptfe", "\xEF\xBB\xBFlambda,thetai,phi,thetar,phir,f_r11\n0.5,10,0,20,0,1\n");
  EXPECT_EQ(DetectFormat(dir / "bom.ptfe"), InputFormat::kPtfe);
  // The quantity: given for a file that does not state it; an override of
  // one that does is noted.
  ImportOptions cos;
  cos.quantity = Quantity::kBrdfCos;
  EXPECT_EQ(Import(dir / "bom.csv", InputFormat::kCsv, cos).quantity, Quantity::kBrdfCos);
  WriteMeasurements(dir / "m.h5", testing::SmallMeasurements(4, 1, 0, 1));
  ImportNotes notes;
  EXPECT_EQ(Import(dir / "m.h5", InputFormat::kAuto, cos, &notes).quantity, Quantity::kBrdfCos);
  ASSERT_EQ(notes.size(), 1u);
  EXPECT_NE(notes[0].find("values read as brdf_cos as given (the file says brdf)"), std::string::npos) << notes[0];
}

// Valid data that are probably misread import with one warning each.
TEST(Importers, BadInputPlausibilityWarnings) {
  ScratchDir dir;
  const std::string h = "theta_i,phi_i,theta_o,phi_o,v\n";
  auto warnings = [&](const std::string& text, InputFormat format, const ImportOptions& o = {}) {
    testing::WriteBytes(dir / "w", text);
    ImportNotes notes;
    Import(dir / "w", format, o, &notes);
    return notes;
  };
  ImportOptions deg;
  deg.degrees = true;
  auto one = [&](const ImportNotes& n, const std::string& what) {
    ASSERT_EQ(n.size(), 1u) << what;
    EXPECT_EQ(n[0].rfind(kImportWarning, 0), 0u) << n[0];
    EXPECT_NE(n[0].find(what), std::string::npos) << n[0];
  };
  one(warnings(h + "0.1,0,0.2,3,1\n1.2,1,0.3,2,1\n", InputFormat::kCsv, deg), "look like radians");
  one(warnings(h + "0.1,0,0.2,180,1\n1.2,90,0.3,270,1\n", InputFormat::kCsv), "look like degrees");
  one(warnings(h + "0.1,0,0.2,3,-1\n1.2,1,0.3,2,-2\n", InputFormat::kCsv), "every value of channel 'v' is negative");
  // Not warned: degrees that span more than 1.6 deg, azimuths within two
  // turns, one negative value among positive ones (noise).
  EXPECT_TRUE(warnings(h + "0.1,0,2,3,1\n", InputFormat::kCsv, deg).empty());
  EXPECT_TRUE(warnings(h + "0.1,-3,0.2,12,1\n", InputFormat::kCsv).empty());
  EXPECT_TRUE(warnings(h + "0.1,0,0.2,3,-1\n1.2,1,0.3,2,2\n", InputFormat::kCsv).empty());
}

}  // namespace
}  // namespace hshfit
