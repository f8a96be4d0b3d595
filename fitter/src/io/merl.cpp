#include "hshfit/merl.h"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <fstream>
#include <sstream>

#include "hsh/error.h"
#include "hsh/halfdiff.h"
#include "hshfit/csv_table.h"

namespace hshfit {
namespace {

constexpr int kPlane = kMerlCells;
constexpr size_t kHeaderBytes = 3 * sizeof(std::int32_t);
constexpr size_t kFileBytes = kHeaderBytes + 3 * sizeof(double) * kPlane;
constexpr const char* kChannels[3] = {"R", "G", "B"};

hsh::HalfDiff CellCentre(int cell) { return MerlCellAngles(cell, 0.5); }

int Clamp(int v, int n) { return std::min(std::max(v, 0), n - 1); }

std::string CellName(int cell) {
  std::ostringstream os;
  os << "cell (" << cell / (kMerlThetaD * kMerlPhiD) << ", " << (cell / kMerlPhiD) % kMerlThetaD
     << ", " << cell % kMerlPhiD << ")";
  return os.str();
}

// The file image: header plus three planes of stored (unscaled) values.
std::string Encode(const std::vector<double>& planes) {
  std::string bytes(kFileBytes, '\0');
  const std::int32_t dims[3] = {kMerlThetaH, kMerlThetaD, kMerlPhiD};
  std::memcpy(bytes.data(), dims, kHeaderBytes);
  std::memcpy(bytes.data() + kHeaderBytes, planes.data(), planes.size() * sizeof(double));
  return bytes;
}

// Stores BRDF `rgb` of `cell` into `planes`; `what` names the source.
void Store(const std::string& path, int cell, const double* rgb, const std::string& what,
           std::vector<double>* planes) {
  for (int c = 0; c < 3; ++c) {
    if (!std::isfinite(rgb[c]) || rgb[c] < 0)
      throw hsh::Error(path + ": " + what + ", channel " + kChannels[c] + ": value " +
                       std::to_string(rgb[c]) +
                       " cannot be stored (MERL needs finite values >= 0)");
    (*planes)[static_cast<size_t>(c) * kPlane + cell] = rgb[c] / kMerlScale[c];
  }
}

}  // namespace

hsh::HalfDiff MerlCellAngles(int cell, double at) {
  const int i = cell / (kMerlThetaD * kMerlPhiD);
  const int j = (cell / kMerlPhiD) % kMerlThetaD;
  const int k = cell % kMerlPhiD;
  hsh::HalfDiff hd;
  const double u = (i + at) / kMerlThetaH;
  hd.theta_h = hsh::kPi / 2 * u * u;
  hd.theta_d = (j + at) * (hsh::kPi / 2) / kMerlThetaD;
  hd.phi_d = (k + at) * hsh::kPi / kMerlPhiD;
  hd.phi_h = 0;
  return hd;
}

int MerlCell(const hsh::Direction& in, const hsh::Direction& out) {
  const hsh::HalfDiff hd = hsh::ToHalfDiff(in, out);
  const double th = std::max(hd.theta_h, 0.0);
  const int i = Clamp(static_cast<int>(std::sqrt(th / (hsh::kPi / 2)) * kMerlThetaH), kMerlThetaH);
  const int j = Clamp(static_cast<int>(hd.theta_d / (hsh::kPi / 2) * kMerlThetaD), kMerlThetaD);
  double pd = hd.phi_d;
  if (pd >= hsh::kPi) pd -= hsh::kPi;
  const int k = Clamp(static_cast<int>(pd / hsh::kPi * kMerlPhiD), kMerlPhiD);
  return (i * kMerlThetaD + j) * kMerlPhiD + k;
}

namespace {

struct Centres {
  hsh::DirectionPairs x;
  std::vector<int> cells;
};

// Computed once: 1.46e6 conversions take ~0.5 s.
const Centres& AllCentres() {
  static const Centres centres = [] {
    Centres c;
    std::vector<hsh::Direction> in, out;
    for (int cell = 0; cell < kPlane; ++cell) {
      hsh::Direction a, b;
      if (!hsh::FromHalfDiff(CellCentre(cell), &a, &b)) continue;
      in.push_back(a);
      out.push_back(b);
      c.cells.push_back(cell);
    }
    c.x.resize(static_cast<Eigen::Index>(in.size()));
    for (size_t s = 0; s < in.size(); ++s) c.x.set(static_cast<Eigen::Index>(s), in[s], out[s]);
    return c;
  }();
  return centres;
}

}  // namespace

hsh::DirectionPairs MerlCellCentres(std::vector<int>* cells) {
  const Centres& c = AllCentres();
  if (cells) *cells = c.cells;
  return c.x;
}

Measurements ReadMerl(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw hsh::Error(path + ": cannot open for reading");
  std::int32_t dims[3] = {0, 0, 0};
  if (!f.read(reinterpret_cast<char*>(dims), kHeaderBytes))
    throw hsh::Error(path + ": truncated MERL file (no 12-byte header)");
  if (dims[0] != kMerlThetaH || dims[1] != kMerlThetaD || dims[2] != kMerlPhiD)
    throw hsh::Error(path + ": MERL header gives dimensions " + std::to_string(dims[0]) + " x " +
                     std::to_string(dims[1]) + " x " + std::to_string(dims[2]) +
                     ", expected 90 x 90 x 180");
  std::vector<double> planes(3 * static_cast<size_t>(kPlane));
  f.read(reinterpret_cast<char*>(planes.data()),
         static_cast<std::streamsize>(planes.size() * sizeof(double)));
  if (static_cast<size_t>(f.gcount()) != planes.size() * sizeof(double))
    throw hsh::Error(path + ": truncated MERL file (" +
                     std::to_string(kHeaderBytes + static_cast<size_t>(f.gcount())) +
                     " bytes, expected " + std::to_string(kFileBytes) + ")");
  if (f.peek() != std::char_traits<char>::eof())
    throw hsh::Error(path + ": MERL file longer than " + std::to_string(kFileBytes) + " bytes");

  const hsh::DirectionPairs& centres = AllCentres().x;
  const std::vector<int>& cells = AllCentres().cells;
  std::vector<Eigen::Index> keep;
  for (size_t s = 0; s < cells.size(); ++s) {
    bool valid = true;
    for (int c = 0; c < 3; ++c) {
      const double v = planes[static_cast<size_t>(c) * kPlane + cells[s]];
      if (!std::isfinite(v))
        throw hsh::Error(path + ": " + CellName(cells[s]) + ", channel " + kChannels[c] +
                         ": value is not finite");
      valid = valid && v >= 0;
    }
    if (valid) keep.push_back(static_cast<Eigen::Index>(s));
  }
  if (keep.empty()) throw hsh::Error(path + ": no valid MERL cell (all values negative)");
  Measurements m;
  m.x.resize(static_cast<Eigen::Index>(keep.size()));
  m.value.resize(m.x.size(), 3);
  for (Eigen::Index r = 0; r < m.x.size(); ++r) {
    const Eigen::Index s = keep[r];
    m.x.set(r, centres.in(s), centres.out(s));
    for (int c = 0; c < 3; ++c)
      m.value(r, c) = planes[static_cast<size_t>(c) * kPlane + cells[s]] * kMerlScale[c];
  }
  m.channels = {"R", "G", "B"};
  m.quantity = Quantity::kBrdf;
  m.source = "MERL " + path;
  m.Validate(path);
  return m;
}

void WriteMerl(const std::string& path, const MerlFunction& fn) {
  std::vector<double> planes(3 * static_cast<size_t>(kPlane), -1.0);
  const hsh::DirectionPairs& x = AllCentres().x;
  const std::vector<int>& cells = AllCentres().cells;
  for (Eigen::Index s = 0; s < x.size(); ++s) {
    const std::array<double, 3> rgb = fn(x.in(s), x.out(s));
    Store(path, cells[s], rgb.data(), CellName(cells[s]), &planes);
  }
  WriteFileAtomically(path, Encode(planes));
}

void WriteMerlTable(const std::string& path, const std::vector<double>& brdf) {
  if (brdf.size() != 3 * static_cast<size_t>(kPlane))
    throw hsh::Error(path + ": a MERL table needs 3 x " + std::to_string(kPlane) + " values, got " +
                     std::to_string(brdf.size()));
  std::vector<double> planes(brdf.size());
  for (size_t v = 0; v < brdf.size(); ++v) {
    const int c = static_cast<int>(v / kPlane), cell = static_cast<int>(v % kPlane);
    if (!std::isfinite(brdf[v]))
      throw hsh::Error(path + ": " + CellName(cell) + ", channel " + kChannels[c] +
                       ": value is not finite");
    planes[v] = brdf[v] / kMerlScale[c];
  }
  WriteFileAtomically(path, Encode(planes));
}

void WriteMerl(const std::string& path, const Measurements& m) {
  m.Validate(path);
  if (m.channels != std::vector<std::string>{"R", "G", "B"})
    throw hsh::Error(path + ": MERL output needs exactly the channels R, G, B");
  const Eigen::MatrixXd f = m.BrdfValues();
  std::vector<double> planes(3 * static_cast<size_t>(kPlane), -1.0);
  std::vector<Eigen::Index> owner(kPlane, -1);
  for (Eigen::Index s = 0; s < m.size(); ++s) {
    const int cell = MerlCell(m.x.in(s), m.x.out(s));
    if (owner[cell] >= 0)
      throw hsh::Error(path + ": samples " + std::to_string(owner[cell]) + " and " +
                       std::to_string(s) + " fall into the same MERL " + CellName(cell));
    owner[cell] = s;
    const double rgb[3] = {f(s, 0), f(s, 1), f(s, 2)};
    Store(path, cell, rgb, "row " + std::to_string(s), &planes);
  }
  WriteFileAtomically(path, Encode(planes));
}

}  // namespace hshfit
