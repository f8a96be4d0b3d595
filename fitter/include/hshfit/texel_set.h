// A spatially varying measurement set (an SVBRDF capture): one measurement
// file (CONVENTIONS.md section 6, so every tool still reads it as one set of
// samples) whose rows are sorted by texel, plus
//   /texels/offsets  int32 [T + 1]: texel t owns rows [offsets[t], offsets[t+1]);
//                    offsets[0] = 0, non-decreasing, offsets[T] = S
//                    (a texel may own no rows: unobserved);
//   /texels attribute width (int, optional): texels per image row, texel t
//                    at pixel (t mod width, t div width); 0 or absent when the
//                    texels are not an image.
// int32 offsets limit a set to 2^31 - 1 samples. The layout is this
// project's extension; it is documented in docs/TEXELS.md.
#pragma once

#include <string>
#include <vector>

#include "hshfit/measurements.h"

namespace hshfit {

struct TexelLayout {
  std::vector<Eigen::Index> offsets;  // T + 1 row offsets
  int width = 0;                      // texels per image row (0: not an image)

  Eigen::Index n_texels() const { return static_cast<Eigen::Index>(offsets.size()) - 1; }
  Eigen::Index begin(Eigen::Index t) const { return offsets[static_cast<size_t>(t)]; }
  Eigen::Index end(Eigen::Index t) const { return offsets[static_cast<size_t>(t) + 1]; }
  // Checks the invariants above for a set of `n_samples` rows; throws
  // hsh::Error "<where>: /texels/offsets: ..." naming the first bad entry.
  void Validate(const std::string& where, Eigen::Index n_samples) const;
};

// True when the file has a /texels group (a spatially varying set).
bool HasTexelLayout(const std::string& path);

// Reads and validates the layout against the file's sample count; throws
// hsh::Error naming the file and the dataset or attribute.
TexelLayout ReadTexelLayout(const std::string& path);

// Writes the measurements and the layout atomically (temporary file, rename
// on success).
void WriteTexelSet(const std::string& path, const Measurements& m, const TexelLayout& layout);

// Per-texel measurement sets joined into one set and its layout (texel t =
// parts[t]); channels, quantity and the presence of sigma must agree.
Measurements JoinTexels(const std::vector<Measurements>& parts, TexelLayout* layout);

// parts + 1 texel boundaries b (b[0] = 0, b[parts] = T, non-decreasing):
// texels [b[r], b[r+1]) hold about S / parts samples each (contiguous
// ranges, so each part is one row range of the file).
std::vector<Eigen::Index> SplitTexels(const TexelLayout& layout, int parts);

}  // namespace hshfit
