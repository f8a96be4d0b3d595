// The HDF5 measurement file: bit-identical round trips, atomic writes, and
// one specific message per kind of malformed file.
#include "hshfit/measurement_file.h"

#include <gtest/gtest.h>

#include <functional>

#include "internal/hdf5_util.h"
#include "io_test_util.h"

namespace hshfit {
namespace {

using testing::ExpectError;
using testing::ScratchDir;

TEST(MeasurementFile, RoundTripIsBitIdentical) {
  ScratchDir dir;
  for (int sigma_cols : {0, 1, 3}) {
    Measurements m = testing::SmallMeasurements(57, 3, sigma_cols, 7 + sigma_cols);
    m.quantity = sigma_cols == 1 ? Quantity::kBrdfCos : Quantity::kBrdf;
    m.source = "round trip \xc2\xb5m, sigma " + std::to_string(sigma_cols);
    m.value(3, 1) = -0.0;  // the sign of zero survives
    const std::string path = dir / "m.h5";
    WriteMeasurements(path, m);
    const Measurements r = ReadMeasurements(path);
    testing::ExpectSameMeasurements(m, r);
    EXPECT_EQ(r.source, m.source);
    EXPECT_TRUE(std::signbit(r.value(3, 1)));
    EXPECT_TRUE(IsHdf5File(path));
    EXPECT_EQ(ReadFormatAttribute(path), "hsh-measurements");
  }
}

TEST(MeasurementFile, FailedWriteLeavesNoFileAndKeepsAnExistingOne) {
  ScratchDir dir;
  Measurements bad = testing::SmallMeasurements(5, 1, 0, 1);
  bad.value(2, 0) = std::nan("");
  const std::string fresh = dir / "fresh.h5";
  ExpectError([&] { WriteMeasurements(fresh, bad); }, {fresh, "row 2", "not finite"});
  EXPECT_FALSE(std::filesystem::exists(fresh));
  const std::string existing = dir / "existing.h5";
  testing::WriteBytes(existing, "keep me");
  ExpectError([&] { WriteMeasurements(existing, bad); }, {existing});
  EXPECT_EQ(testing::ReadBytes(existing), "keep me");
  EXPECT_EQ(dir.Entries(), 1);  // no temporary file left behind
  const std::string nowhere = dir / "no/such/dir/m.h5";
  ExpectError([&] { WriteMeasurements(nowhere, testing::SmallMeasurements(5, 1, 0, 1)); },
              {"cannot create"});
  EXPECT_EQ(dir.Entries(), 1);
}

// Writes a measurement file through the raw HDF5 helpers, letting each case
// break one thing. The defaults give a valid file of S = 4 samples, C = 2.
struct RawFile {
  std::string format = "hsh-measurements";
  int version = 1;
  std::string quantity = "brdf";
  Eigen::VectorXd theta_i = Eigen::VectorXd::Constant(4, 0.5), phi_i = Eigen::VectorXd::Zero(4),
                  theta_o = Eigen::VectorXd::Constant(4, 0.7), phi_o = Eigen::VectorXd::Ones(4);
  Eigen::MatrixXd value = Eigen::MatrixXd::Constant(4, 2, 0.3);
  int value_rank = 2;
  std::vector<std::string> channels = {"a", "b"};
  Eigen::MatrixXd sigma;
  bool write_theta_o = true;

  void Write(const std::string& path) const {
    h5::WriteAtomically(path, [&](h5::File& f) {
      if (!format.empty()) h5::WriteFormat(f, format, version);
      if (!quantity.empty()) f.WriteString("/", "quantity", quantity);
      f.CreateGroup("/samples");
      f.WriteDoubles("/samples/theta_i", theta_i, 1);
      f.WriteDoubles("/samples/phi_i", phi_i, 1);
      if (write_theta_o) f.WriteDoubles("/samples/theta_o", theta_o, 1);
      f.WriteDoubles("/samples/phi_o", phi_o, 1);
      f.WriteDoubles("/samples/value", value, value_rank);
      f.WriteStrings("/samples/value", "channels", channels);
      if (sigma.size()) f.WriteDoubles("/samples/sigma", sigma, 2);
    });
  }
};

struct BadCase {
  const char* name;
  std::function<void(const std::string& path)> make;
  std::vector<std::string> message;
};

TEST(MeasurementFile, EachMalformedFileGetsItsOwnMessage) {
  ScratchDir dir;
  std::string valid_bytes;
  {
    RawFile().Write(dir / "valid.h5");
    valid_bytes = testing::ReadBytes(dir / "valid.h5");
    ASSERT_NO_THROW(ReadMeasurements(dir / "valid.h5"));  // the baseline is valid
  }
  auto raw = [](std::function<void(RawFile&)> edit) {
    return [edit](const std::string& path) {
      RawFile r;
      edit(r);
      r.Write(path);
    };
  };
  const std::vector<BadCase> cases = {
      {"empty file", [](const std::string& p) { testing::WriteBytes(p, ""); }, {"not an HDF5 file"}},
      {"text file", [](const std::string& p) { testing::WriteBytes(p, "theta_i,phi_i\n1,2\n"); },
       {"not an HDF5 file"}},
      {"truncated", [&](const std::string& p) { testing::WriteBytes(p, valid_bytes.substr(0, 900)); },
       {"truncated or corrupt"}},
      {"no format", raw([](RawFile& r) { r.format = ""; }), {"attribute format", "missing"}},
      {"wrong format", raw([](RawFile& r) { r.format = "hsh-model"; }),
       {"attribute format", "'hsh-model', expected 'hsh-measurements'"}},
      {"version 2", raw([](RawFile& r) { r.version = 2; }), {"attribute format_version", "2"}},
      {"missing dataset", raw([](RawFile& r) { r.write_theta_o = false; }),
       {"/samples/theta_o", "missing"}},
      {"mismatched lengths", raw([](RawFile& r) { r.phi_o = Eigen::VectorXd::Ones(3); }),
       {"/samples/phi_o", "length 3 differs"}},
      {"empty datasets",
       raw([](RawFile& r) {
         r.theta_i.resize(0); r.phi_i.resize(0); r.theta_o.resize(0); r.phi_o.resize(0);
         r.value.resize(0, 2);
       }),
       {"/samples/theta_i", "empty dataset"}},
      {"value rows", raw([](RawFile& r) { r.value = Eigen::MatrixXd::Constant(5, 2, 0.3); }),
       {"/samples/value", "5 rows, expected S = 4"}},
      {"value rank 1", raw([](RawFile& r) { r.value = Eigen::MatrixXd::Constant(4, 1, 0.3); r.value_rank = 1; r.channels = {"a"}; }),
       {"/samples/value", "expected a 2-D dataset"}},
      {"channel count", raw([](RawFile& r) { r.channels = {"a"}; }),
       {"/samples/value attribute channels", "1 names for 2 channels"}},
      {"duplicate channels", raw([](RawFile& r) { r.channels = {"a", "a"}; }), {"not unique"}},
      {"missing quantity", raw([](RawFile& r) { r.quantity = ""; }), {"attribute quantity", "missing"}},
      {"bad quantity", raw([](RawFile& r) { r.quantity = "radiance"; }),
       {"attribute quantity", "unknown quantity 'radiance'"}},
      {"NaN value", raw([](RawFile& r) { r.value(2, 1) = std::nan(""); }), {"row 2", "not finite"}},
      {"inf angle", raw([](RawFile& r) { r.phi_i[1] = INFINITY; }), {"row 1", "phi_i is not finite"}},
      {"theta > 90 deg", raw([](RawFile& r) { r.theta_o[3] = 1.6; }), {"row 3", "theta_o = 1.6"}},
      {"negative theta", raw([](RawFile& r) { r.theta_i[0] = -0.1; }), {"row 0", "theta_i"}},
      {"negative sigma", raw([](RawFile& r) { r.sigma = Eigen::MatrixXd::Constant(4, 2, -1.0); }),
       {"sigma must be finite and > 0"}},
      {"sigma shape", raw([](RawFile& r) { r.sigma = Eigen::MatrixXd::Constant(4, 3, 1.0); }),
       {"/samples/sigma", "shape must be"}},
  };
  for (const auto& c : cases) {
    const std::string path = dir / (std::string("bad_") + std::to_string(&c - cases.data()) + ".h5");
    c.make(path);
    testing::ExpectErrorAt([&] { ReadMeasurements(path); }, path, c.message, c.name);
  }
}

// A small file may declare a huge dataset (chunked, never written: all fill
// value). Reading it is refused with the memory it needs, before allocating.
TEST(MeasurementFile, BadInputHugeDeclaredSizeIsRefusedBeforeReading) {
  ScratchDir dir;
  const std::string path = dir / "huge.h5";
  WriteMeasurements(path, testing::SmallMeasurements(4, 1, 0, 1));
  // 2^31 samples, the most a dataset may declare (hdf5_util.cpp): 8 bytes x
  // 6 doubles each is 103 GB, more than the machines this suite runs on.
  const hsize_t n = hsize_t(1) << 31, chunk = 1024;
  {
    h5::Handle f(H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT), H5Fclose);
    ASSERT_TRUE(f.valid());
    h5::Handle space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    h5::Handle dcpl(H5Pcreate(H5P_DATASET_CREATE), H5Pclose);
    ASSERT_GE(H5Pset_chunk(dcpl.get(), 1, &chunk), 0);
    for (const char* a : {"theta_i", "phi_i", "theta_o", "phi_o"}) {
      const std::string name = std::string("/samples/") + a;
      ASSERT_GE(H5Ldelete(f.get(), name.c_str(), H5P_DEFAULT), 0);
      h5::Handle d(H5Dcreate2(f.get(), name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT, dcpl.get(), H5P_DEFAULT),
                   H5Dclose);
      ASSERT_TRUE(d.valid()) << name;
    }
  }
  EXPECT_LT(std::filesystem::file_size(path), 100000u);  // small on disk
  testing::ExpectErrorAt([&] { ReadMeasurements(path); }, path,
                         {"reading 2147483648 samples x 1 channels needs about", "this process may use"}, "huge");
}

TEST(MeasurementFile, MissingFileIsReported) {
  ExpectError([] { ReadMeasurements("/nonexistent/x.h5"); }, {"/nonexistent/x.h5", "cannot open"});
  EXPECT_FALSE(IsHdf5File("/nonexistent/x.h5"));
}

}  // namespace
}  // namespace hshfit
