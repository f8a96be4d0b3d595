#include "hshfit/measurement_file.h"

#include "hdf5_util.h"
#include "hsh/error.h"

namespace hshfit {
namespace {

constexpr const char* kFormat = "hsh-measurements";
constexpr int kFormatVersion = 1;
constexpr const char* kAngles[4] = {"theta_i", "phi_i", "theta_o", "phi_o"};

std::string Samples(const std::string& name) { return "/samples/" + name; }

}  // namespace

Measurements ReadMeasurements(const std::string& path) {
  const h5::File f = h5::File::OpenRead(path);
  h5::CheckFormat(f, kFormat, kFormatVersion);
  Measurements m;

  // Direction pairs: four float64 [S] of one length S > 0.
  Eigen::VectorXd* angles[4] = {&m.x.theta_i, &m.x.phi_i, &m.x.theta_o, &m.x.phi_o};
  for (int k = 0; k < 4; ++k) {
    const std::string name = Samples(kAngles[k]);
    if (f.Shape(name).size() != 1) f.Fail(name, "expected a 1-D dataset [S]");
    *angles[k] = f.ReadDoubles(name).col(0);
    if (angles[k]->size() == 0) f.Fail(name, "empty dataset (no samples)");
    if (angles[k]->size() != angles[0]->size())
      f.Fail(name, "length " + std::to_string(angles[k]->size()) + " differs from " +
                       Samples(kAngles[0]) + " (" + std::to_string(angles[0]->size()) + ")");
  }
  const Eigen::Index n = m.x.theta_i.size();

  const std::string value = Samples("value");
  if (f.Shape(value).size() != 2) f.Fail(value, "expected a 2-D dataset [S, C]");
  m.value = f.ReadDoubles(value);
  if (m.value.rows() != n)
    f.Fail(value, std::to_string(m.value.rows()) + " rows, expected S = " + std::to_string(n));
  if (m.value.cols() == 0) f.Fail(value, "no channels (C = 0)");
  if (!f.HasAttribute(value, "channels")) f.Fail(value + " attribute channels", "missing");
  m.channels = f.ReadStrings(value, "channels");
  if (static_cast<Eigen::Index>(m.channels.size()) != m.value.cols())
    f.Fail(value + " attribute channels", std::to_string(m.channels.size()) + " names for " +
                                              std::to_string(m.value.cols()) + " channels");

  const std::string sigma = Samples("sigma");
  if (f.HasObject(sigma)) {
    m.sigma = f.ReadDoubles(sigma);
    if (m.sigma.rows() != n || (m.sigma.cols() != 1 && m.sigma.cols() != m.value.cols()))
      f.Fail(sigma, "shape must be [S] or [S, C] with S = " + std::to_string(n) +
                        ", C = " + std::to_string(m.value.cols()));
  }

  if (!f.HasAttribute("/", "quantity")) f.Fail("attribute quantity", "missing");
  const std::string quantity = f.ReadString("/", "quantity");
  try {
    m.quantity = QuantityFromString(quantity);
  } catch (const hsh::Error& e) {
    f.Fail("attribute quantity", e.what());
  }
  if (f.HasAttribute("/", "source")) m.source = f.ReadString("/", "source");
  m.Validate(path);
  return m;
}

void WriteMeasurements(const std::string& path, const Measurements& m) {
  m.Validate(path);
  h5::WriteAtomically(path, [&](h5::File& f) {
    h5::WriteFormat(f, kFormat, kFormatVersion);
    f.WriteString("/", "quantity", ToString(m.quantity));
    f.WriteString("/", "source", m.source);
    f.CreateGroup("/samples");
    const Eigen::VectorXd* angles[4] = {&m.x.theta_i, &m.x.phi_i, &m.x.theta_o, &m.x.phi_o};
    for (int k = 0; k < 4; ++k) f.WriteDoubles(Samples(kAngles[k]), *angles[k], 1);
    f.WriteDoubles(Samples("value"), m.value, 2);
    f.WriteStrings(Samples("value"), "channels", m.channels);
    if (m.sigma.size()) f.WriteDoubles(Samples("sigma"), m.sigma, m.sigma.cols() == 1 ? 1 : 2);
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
