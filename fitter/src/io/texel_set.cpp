#include "hshfit/texel_set.h"

#include <algorithm>
#include <limits>

#include "internal/hdf5_util.h"
#include "hsh/error.h"
#include "hshfit/measurement_file.h"
#include "internal/measurement_datasets.h"

namespace hshfit {
namespace {

constexpr const char* kOffsets = "/texels/offsets";

}  // namespace

void TexelLayout::Validate(const std::string& where, Eigen::Index n_samples) const {
  auto fail = [&](const std::string& what) { throw hsh::Error(where + ": " + kOffsets + ": " + what); };
  if (offsets.size() < 2) fail("needs T + 1 >= 2 entries (at least one texel)");
  if (offsets.front() != 0) fail("entry 0 is " + std::to_string(offsets.front()) + ", expected 0");
  for (size_t t = 1; t < offsets.size(); ++t)
    if (offsets[t] < offsets[t - 1])
      fail("entry " + std::to_string(t) + " (" + std::to_string(offsets[t]) + ") is below entry " +
           std::to_string(t - 1) + " (" + std::to_string(offsets[t - 1]) + "): offsets must not decrease");
  if (offsets.back() != n_samples)
    fail("last entry is " + std::to_string(offsets.back()) + ", expected the sample count S = " +
         std::to_string(n_samples));
  if (width < 0) throw hsh::Error(where + ": /texels attribute width: must be >= 0");
}

bool HasTexelLayout(const std::string& path) { return h5::File::OpenRead(path).HasObject("/texels"); }

TexelLayout ReadTexelLayout(const std::string& path) {
  const Eigen::Index n = CountMeasurements(path);  // checks the format attributes
  const h5::File f = h5::File::OpenRead(path);
  if (!f.HasObject("/texels")) f.Fail("/texels", "missing: not a spatially varying set (docs/TEXELS.md)");
  if (f.Shape(kOffsets).size() != 1) f.Fail(kOffsets, "expected a 1-D dataset [T + 1]");
  const auto raw = f.ReadIntegers(kOffsets);
  TexelLayout layout;
  layout.offsets.assign(raw.data(), raw.data() + raw.size());
  if (f.HasAttribute("/texels", "width")) {
    const long long w = f.ReadInteger("/texels", "width");
    if (w < 0 || w > raw.size()) f.Fail("/texels attribute width", std::to_string(w) + " out of range");
    layout.width = static_cast<int>(w);
  }
  layout.Validate(path, n);
  return layout;
}

void WriteTexelSet(const std::string& path, const Measurements& m, const TexelLayout& layout) {
  m.Validate(path);
  layout.Validate(path, m.size());
  if (m.size() > std::numeric_limits<int>::max())
    throw hsh::Error(path + ": " + std::to_string(m.size()) + " samples exceed the int32 offsets of a texel set");
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic> offsets(static_cast<Eigen::Index>(layout.offsets.size()), 1);
  for (size_t t = 0; t < layout.offsets.size(); ++t)
    offsets(static_cast<Eigen::Index>(t), 0) = static_cast<int>(layout.offsets[t]);
  h5::WriteAtomically(path, [&](h5::File& f) {
    WriteMeasurementDatasets(f, m);
    f.CreateGroup("/texels");
    f.WriteIntegers(kOffsets, offsets, 1);
    f.WriteInteger("/texels", "width", layout.width);
  });
}

Measurements JoinTexels(const std::vector<Measurements>& parts, TexelLayout* layout) {
  HSH_CHECK(!parts.empty(), "JoinTexels needs at least one texel");
  layout->offsets.assign(1, 0);
  Eigen::Index n = 0;
  for (size_t t = 0; t < parts.size(); ++t) {
    const Measurements& p = parts[t];
    // Sigma columns: 0 without sigma, 1 or C with it (also for a texel without samples).
    if (p.channels != parts[0].channels || p.quantity != parts[0].quantity || p.sigma.cols() != parts[0].sigma.cols())
      throw hsh::Error("texel " + std::to_string(t) +
                       ": channels, quantity or sigma differ from texel 0's; a texel set shares them");
    n += p.size();
    layout->offsets.push_back(n);
  }
  Measurements m;
  m.x.resize(n);
  m.value.resize(n, parts[0].value.cols());
  if (parts[0].sigma.cols()) m.sigma.resize(n, parts[0].sigma.cols());
  Eigen::Index row = 0;
  for (const Measurements& p : parts) {
    for (Eigen::Index s = 0; s < p.size(); ++s) m.x.set(row + s, p.x.in(s), p.x.out(s));
    m.value.middleRows(row, p.size()) = p.value;
    if (p.sigma.cols()) m.sigma.middleRows(row, p.size()) = p.sigma;
    row += p.size();
  }
  m.channels = parts[0].channels;
  m.quantity = parts[0].quantity;
  m.source = parts[0].source;
  return m;
}

std::vector<Eigen::Index> SplitTexels(const TexelLayout& layout, int parts) {
  HSH_CHECK(parts >= 1, "SplitTexels needs parts >= 1");
  const Eigen::Index total = layout.offsets.back(), texels = layout.n_texels();
  std::vector<Eigen::Index> b(static_cast<size_t>(parts) + 1, 0);
  for (int r = 1; r < parts; ++r) {
    // Part r starts at the first texel whose rows start at or after r S / parts.
    const Eigen::Index target = (total * r + parts - 1) / parts;
    const auto it = std::lower_bound(layout.offsets.begin(), layout.offsets.end() - 1, target);
    const Eigen::Index t = static_cast<Eigen::Index>(it - layout.offsets.begin());
    b[static_cast<size_t>(r)] = std::max(b[static_cast<size_t>(r) - 1], std::min(t, texels));
  }
  b[static_cast<size_t>(parts)] = texels;
  return b;
}

}  // namespace hshfit
