// Shared helpers of the I/O tests: a scratch directory per test, file bytes,
// and small valid measurement sets.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <cstring>
#include <filesystem>
#include <fstream>
#include <random>
#include <sstream>
#include <string>

#include "hsh/error.h"
#include "hshfit/measurements.h"

namespace hshfit::testing {

// A fresh directory under the system temp dir, removed at destruction.
class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = std::string("hshfit_io_") + (info ? info->test_suite_name() : "x") + "_" +
                       (info ? info->name() : "y") + "_" + std::to_string(::getpid());
    for (char& c : name)
      if (c == '/') c = '_';
    path_ = std::filesystem::temp_directory_path() / name;
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() { std::filesystem::remove_all(path_); }
  std::string operator/(const std::string& file) const { return (path_ / file).string(); }
  // Number of directory entries (to check that no temporary file is left).
  int Entries() const {
    int n = 0;
    for (const auto& e : std::filesystem::directory_iterator(path_)) (void)e, ++n;
    return n;
  }

 private:
  std::filesystem::path path_;
};

inline std::string ReadBytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

inline void WriteBytes(const std::string& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << bytes;
}

// S random samples with C channels (names c0, c1, ...), optional sigma
// with `sigma_cols` columns (0: none).
inline Measurements SmallMeasurements(Eigen::Index s, int c, int sigma_cols, std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  Measurements m;
  m.x.resize(s);
  for (Eigen::Index k = 0; k < s; ++k)
    m.x.set(k, {std::acos(u(rng)), 2 * hsh::kPi * u(rng)}, {std::acos(u(rng)), 2 * hsh::kPi * u(rng)});
  m.value.resize(s, c);
  for (Eigen::Index k = 0; k < m.value.size(); ++k) m.value.data()[k] = u(rng) * 3 - 0.5;
  for (int k = 0; k < c; ++k) m.channels.push_back("c" + std::to_string(k));
  if (sigma_cols) {
    m.sigma.resize(s, sigma_cols);
    for (Eigen::Index k = 0; k < m.sigma.size(); ++k) m.sigma.data()[k] = 0.01 + u(rng);
  }
  m.source = "test";
  return m;
}

// Bitwise equality of two matrices (NaN-safe, distinguishes -0 and 0).
inline bool BitEqual(const Eigen::MatrixXd& a, const Eigen::MatrixXd& b) {
  if (a.rows() != b.rows() || a.cols() != b.cols()) return false;
  return a.size() == 0 || std::memcmp(a.data(), b.data(), sizeof(double) * a.size()) == 0;
}

inline void ExpectSameMeasurements(const Measurements& a, const Measurements& b) {
  EXPECT_TRUE(BitEqual(a.x.theta_i, b.x.theta_i));
  EXPECT_TRUE(BitEqual(a.x.phi_i, b.x.phi_i));
  EXPECT_TRUE(BitEqual(a.x.theta_o, b.x.theta_o));
  EXPECT_TRUE(BitEqual(a.x.phi_o, b.x.phi_o));
  EXPECT_TRUE(BitEqual(a.value, b.value));
  EXPECT_TRUE(BitEqual(a.sigma, b.sigma));
  EXPECT_EQ(a.channels, b.channels);
  EXPECT_EQ(a.quantity, b.quantity);
}

// Runs `f`, expecting hsh::Error whose message contains every one of `parts`.
template <typename F>
void ExpectError(F&& f, std::initializer_list<std::string> parts, const std::string& label = "") {
  try {
    f();
    ADD_FAILURE() << label << ": no error, expected one containing '" << *parts.begin() << "'";
  } catch (const hsh::Error& e) {
    for (const auto& p : parts)
      EXPECT_NE(std::string(e.what()).find(p), std::string::npos)
          << label << ": message '" << e.what() << "' lacks '" << p << "'";
  }
}

// As ExpectError, and the message is one line starting with `path`.
template <typename F>
void ExpectErrorAt(F&& f, const std::string& path, const std::vector<std::string>& parts,
                   const std::string& label) {
  try {
    f();
    ADD_FAILURE() << label << ": no error";
  } catch (const hsh::Error& e) {
    const std::string what = e.what();
    EXPECT_EQ(what.rfind(path, 0), 0u) << label << ": message does not start with the file: " << what;
    for (const auto& part : parts)
      EXPECT_NE(what.find(part), std::string::npos) << label << ": '" << what << "' lacks '" << part << "'";
    EXPECT_EQ(what.find('\n'), std::string::npos) << label << ": more than one line";
  }
}

}  // namespace hshfit::testing
