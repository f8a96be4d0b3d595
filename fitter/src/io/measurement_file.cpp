#include "hshfit/measurement_file.h"

#include "internal/hdf5_util.h"
#include "internal/measurement_datasets.h"
#include "hsh/error.h"
#include "hshfit/memory_budget.h"

namespace hshfit {
namespace {

constexpr const char* kFormat = "hsh-measurements";
constexpr int kFormatVersion = 1;
constexpr const char* kAngles[4] = {"theta_i", "phi_i", "theta_o", "phi_o"};

std::string Samples(const std::string& name) { return "/samples/" + name; }

}  // namespace

namespace {

// Rows [begin, end) of the file (end < 0: all rows), checked as described
// in the header.
Measurements ReadRows(const std::string& path, Eigen::Index begin, Eigen::Index end) {
  const h5::File f = h5::File::OpenRead(path);
  h5::CheckFormat(f, kFormat, kFormatVersion);
  Measurements m;

  // Direction pairs: four float64 [S] of one length S > 0.
  std::vector<hsize_t> shape[4];
  for (int k = 0; k < 4; ++k) {
    const std::string name = Samples(kAngles[k]);
    shape[k] = f.Shape(name);
    if (shape[k].size() != 1) f.Fail(name, "expected a 1-D dataset [S]");
    if (shape[k][0] == 0) f.Fail(name, "empty dataset (no samples)");
    if (shape[k][0] != shape[0][0])
      f.Fail(name, "length " + std::to_string(shape[k][0]) + " differs from " + Samples(kAngles[0]) + " (" +
                       std::to_string(shape[0][0]) + ")");
  }
  const Eigen::Index n = static_cast<Eigen::Index>(shape[0][0]);
  if (end < 0) end = n;
  if (begin < 0 || begin >= end || end > n)
    f.Fail(Samples(kAngles[0]), "rows [" + std::to_string(begin) + ", " + std::to_string(end) +
                                    ") are not a non-empty range of the " + std::to_string(n) + " samples");
  const hsize_t b = static_cast<hsize_t>(begin), e = static_cast<hsize_t>(end);
  {
    // Before any read: the rows' four angles, values and sigmas as doubles
    // (a small file may declare a huge dataset that is mostly fill value).
    const std::string value = Samples("value");
    const std::vector<hsize_t> vs = f.HasObject(value) ? f.Shape(value) : std::vector<hsize_t>{};
    const double channels = vs.size() == 2 ? static_cast<double>(vs[1]) : 1.0;
    CheckMemory(path, "reading " + std::to_string(e - b) + " samples x " + std::to_string(static_cast<long long>(channels)) +
                          " channels", 8.0 * static_cast<double>(e - b) * (4 + 2 * channels));
  }
  Eigen::VectorXd* angles[4] = {&m.x.theta_i, &m.x.phi_i, &m.x.theta_o, &m.x.phi_o};
  for (int k = 0; k < 4; ++k) *angles[k] = f.ReadDoubleRows(Samples(kAngles[k]), b, e).col(0);

  const std::string value = Samples("value");
  const std::vector<hsize_t> vshape = f.Shape(value);
  if (vshape.size() != 2) f.Fail(value, "expected a 2-D dataset [S, C]");
  if (static_cast<Eigen::Index>(vshape[0]) != n)
    f.Fail(value, std::to_string(vshape[0]) + " rows, expected S = " + std::to_string(n));
  if (vshape[1] == 0) f.Fail(value, "no channels (C = 0)");
  m.value = f.ReadDoubleRows(value, b, e);
  if (!f.HasAttribute(value, "channels")) f.Fail(value + " attribute channels", "missing");
  m.channels = f.ReadStrings(value, "channels");
  if (static_cast<Eigen::Index>(m.channels.size()) != m.value.cols())
    f.Fail(value + " attribute channels", std::to_string(m.channels.size()) + " names for " +
                                              std::to_string(m.value.cols()) + " channels");

  const std::string sigma = Samples("sigma");
  if (f.HasObject(sigma)) {
    const std::vector<hsize_t> sshape = f.Shape(sigma);
    const hsize_t scols = sshape.size() == 2 ? sshape[1] : 1;
    if (sshape.empty() || sshape.size() > 2 || static_cast<Eigen::Index>(sshape[0]) != n ||
        (scols != 1 && scols != vshape[1]))
      f.Fail(sigma, "shape must be [S] or [S, C] with S = " + std::to_string(n) +
                        ", C = " + std::to_string(vshape[1]));
    m.sigma = f.ReadDoubleRows(sigma, b, e);
  }

  if (!f.HasAttribute("/", "quantity")) f.Fail("attribute quantity", "missing");
  const std::string quantity = f.ReadString("/", "quantity");
  try {
    m.quantity = QuantityFromString(quantity);
  } catch (const hsh::Error& e) {
    f.Fail("attribute quantity", e.what());
  }
  if (f.HasAttribute("/", "source")) m.source = f.ReadString("/", "source");
  m.Validate(path, begin);
  return m;
}

}  // namespace

Measurements ReadMeasurements(const std::string& path) { return ReadRows(path, 0, -1); }

Measurements ReadMeasurements(const std::string& path, Eigen::Index begin, Eigen::Index end) {
  return ReadRows(path, begin, end);
}

Eigen::Index CountMeasurements(const std::string& path) {
  const h5::File f = h5::File::OpenRead(path);
  h5::CheckFormat(f, kFormat, kFormatVersion);
  const std::string name = Samples(kAngles[0]);
  const std::vector<hsize_t> shape = f.Shape(name);
  if (shape.size() != 1) f.Fail(name, "expected a 1-D dataset [S]");
  return static_cast<Eigen::Index>(shape[0]);
}

void WriteMeasurementDatasets(h5::File& f, const Measurements& m) {
  h5::WriteFormat(f, kFormat, kFormatVersion);
  f.WriteString("/", "quantity", ToString(m.quantity));
  f.WriteString("/", "source", m.source);
  f.CreateGroup("/samples");
  const Eigen::VectorXd* angles[4] = {&m.x.theta_i, &m.x.phi_i, &m.x.theta_o, &m.x.phi_o};
  for (int k = 0; k < 4; ++k) f.WriteDoubles(Samples(kAngles[k]), *angles[k], 1);
  f.WriteDoubles(Samples("value"), m.value, 2);
  f.WriteStrings(Samples("value"), "channels", m.channels);
  if (m.sigma.size()) f.WriteDoubles(Samples("sigma"), m.sigma, m.sigma.cols() == 1 ? 1 : 2);
}

void WriteMeasurements(const std::string& path, const Measurements& m) { WriteMeasurements(path, m, {}); }

void WriteMeasurements(const std::string& path, const Measurements& m, const std::vector<ExtraSampleDataset>& extra) {
  m.Validate(path);
  for (const auto& e : extra)
    if (e.values.rows() != m.size() || e.values.cols() != m.n_channels() || e.name.empty() ||
        e.name == "value" || e.name == "sigma" || e.name.find('/') != std::string::npos)
      throw hsh::Error(path + ": extra dataset '" + e.name + "' must be named freely and be S x C");
  h5::WriteAtomically(path, [&](h5::File& f) {
    WriteMeasurementDatasets(f, m);
    for (const auto& e : extra) {
      f.WriteDoubles(Samples(e.name), e.values, 2);
      for (const auto& [name, v] : e.attributes) f.WriteDouble(Samples(e.name), name, v);
    }
  });
}

bool IsHdf5File(const std::string& path) { return h5::HasHdf5Signature(path); }

std::string ReadFormatAttribute(const std::string& path) {
  const h5::File f = h5::File::OpenRead(path);
  if (!f.HasAttribute("/", "format") || f.KindOfAttribute("/", "format") != h5::AttributeKind::kString)
    return "";
  return f.ReadString("/", "format");
}

}  // namespace hshfit
