#include "internal/hdf5_util.h"

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <limits>
#include <mutex>

#include "hsh/error.h"
#include "internal/output_target.h"

namespace hshfit::h5 {
namespace {

// HDF5 prints its error stack to stderr by default; every failure here is
// reported through hsh::Error instead.
void SilenceHdf5() {
  static std::once_flag once;
  std::call_once(once, [] { H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr); });
}

using RowMajor = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
using IntMatrix = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic>;
using IntRowMajor = Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

Handle VariableString() {
  Handle t(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(t.get(), H5T_VARIABLE);
  H5Tset_cset(t.get(), H5T_CSET_UTF8);
  return t;
}

// Largest element count a dataset may claim before we allocate for it
// (corrupt files can declare absurd shapes).
constexpr hsize_t kMaxElements = hsize_t(1) << 31;

}  // namespace

Handle& Handle::operator=(Handle&& o) noexcept {
  if (this != &o) {
    Reset();
    id_ = o.id_;
    close_ = o.close_;
    o.id_ = -1;
  }
  return *this;
}

bool Handle::Reset() {
  bool ok = true;
  if (id_ >= 0 && close_) ok = close_(id_) >= 0;
  id_ = -1;
  return ok;
}

void File::Fail(const std::string& obj, const std::string& what) const {
  throw hsh::Error(path_ + ": " + obj + ": " + what);
}

std::string File::AttrName(const std::string& obj, const std::string& name) const {
  return obj == "/" ? "attribute " + name : obj + " attribute " + name;
}

File File::OpenRead(const std::string& path) {
  SilenceHdf5();
  {
    std::ifstream probe(path, std::ios::binary);
    if (!probe) throw hsh::Error(path + ": cannot open for reading");
  }
  if (!HasHdf5Signature(path)) throw hsh::Error(path + ": not an HDF5 file (no HDF5 signature)");
  Handle f(H5Fopen(path.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT), H5Fclose);
  if (!f.valid()) throw hsh::Error(path + ": cannot read the HDF5 file (truncated or corrupt)");
  return File(path, std::move(f));
}

File File::Create(const std::string& path, const std::string& display) {
  SilenceHdf5();
  const std::string name = display.empty() ? path : display;
  Handle f(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
  if (!f.valid()) throw hsh::Error(name + ": cannot create the output file");
  return File(name, std::move(f));
}

void File::Close() {
  if (!file_.Reset()) throw hsh::Error(path_ + ": error while closing the HDF5 file");
}

Handle File::OpenObject(const std::string& obj) const {
  if (!HasObject(obj)) Fail(obj, "missing");
  Handle o(H5Oopen(file_.get(), obj.c_str(), H5P_DEFAULT), H5Oclose);
  if (!o.valid()) Fail(obj, "cannot open (corrupt file?)");
  return o;
}

bool File::HasObject(const std::string& obj) const {
  if (obj == "/") return true;
  // Check each path component, as H5Lexists requires the parents to exist.
  size_t pos = 0;
  while (pos != std::string::npos) {
    pos = obj.find('/', pos + 1);
    const std::string prefix = obj.substr(0, pos);
    if (H5Lexists(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (H5Oexists_by_name(file_.get(), prefix.c_str(), H5P_DEFAULT) <= 0) return false;
  }
  return true;
}

bool File::HasAttribute(const std::string& obj, const std::string& name) const {
  if (!HasObject(obj)) return false;
  return H5Aexists_by_name(file_.get(), obj.c_str(), name.c_str(), H5P_DEFAULT) > 0;
}

std::vector<std::string> File::AttributeNames(const std::string& obj) const {
  Handle o = OpenObject(obj);
  H5O_info_t info;
  if (H5Oget_info2(o.get(), &info, H5O_INFO_NUM_ATTRS) < 0) Fail(obj, "cannot list attributes");
  std::vector<std::string> names;
  for (hsize_t k = 0; k < info.num_attrs; ++k) {
    const ssize_t len = H5Aget_name_by_idx(o.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, nullptr, 0,
                                           H5P_DEFAULT);
    if (len < 0) Fail(obj, "cannot read attribute names");
    std::string name(static_cast<size_t>(len) + 1, '\0');
    H5Aget_name_by_idx(o.get(), ".", H5_INDEX_NAME, H5_ITER_INC, k, name.data(), name.size(),
                       H5P_DEFAULT);
    name.resize(static_cast<size_t>(len));
    names.push_back(name);
  }
  return names;
}

Handle File::OpenAttribute(const std::string& obj, const std::string& name) const {
  if (!HasAttribute(obj, name)) Fail(AttrName(obj, name), "missing");
  Handle a(H5Aopen_by_name(file_.get(), obj.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.valid()) Fail(AttrName(obj, name), "cannot open (corrupt file?)");
  return a;
}

namespace {

// Number of elements of a dataspace; -1 for a null or invalid space, 1 for
// a scalar. `rank` receives the rank (0 for scalars).
long long Elements(hid_t space, int* rank, std::vector<hsize_t>* dims) {
  const H5S_class_t cls = H5Sget_simple_extent_type(space);
  if (cls == H5S_SCALAR) {
    *rank = 0;
    if (dims) dims->clear();
    return 1;
  }
  if (cls != H5S_SIMPLE) return -1;
  const int r = H5Sget_simple_extent_ndims(space);
  if (r < 0 || r > 8) return -1;
  std::vector<hsize_t> d(static_cast<size_t>(r));
  if (H5Sget_simple_extent_dims(space, d.data(), nullptr) < 0) return -1;
  long long n = 1;
  for (hsize_t x : d) {
    if (x > kMaxElements) return -1;
    n *= static_cast<long long>(x);
    if (n > static_cast<long long>(kMaxElements)) return -1;
  }
  *rank = r;
  if (dims) *dims = d;
  return n;
}

}  // namespace

AttributeKind File::KindOfAttribute(const std::string& obj, const std::string& name) const {
  Handle a = OpenAttribute(obj, name);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if (!type.valid() || !space.valid()) return AttributeKind::kOther;
  int rank = 0;
  const long long n = Elements(space.get(), &rank, nullptr);
  const H5T_class_t cls = H5Tget_class(type.get());
  if (cls == H5T_STRING) {
    if (rank == 0) return AttributeKind::kString;
    if (rank == 1 && n >= 0) return AttributeKind::kStringArray;
    return AttributeKind::kOther;
  }
  if (n != 1) return AttributeKind::kOther;
  if (cls == H5T_FLOAT) return AttributeKind::kFloat;
  if (cls == H5T_INTEGER) return AttributeKind::kInteger;
  return AttributeKind::kOther;
}

std::vector<std::string> File::ReadStrings(const std::string& obj, const std::string& name) const {
  const std::string what = AttrName(obj, name);
  Handle a = OpenAttribute(obj, name);
  Handle type(H5Aget_type(a.get()), H5Tclose);
  Handle space(H5Aget_space(a.get()), H5Sclose);
  if (!type.valid() || !space.valid()) Fail(what, "cannot read (corrupt file?)");
  if (H5Tget_class(type.get()) != H5T_STRING) Fail(what, "not a string");
  int rank = 0;
  const long long n = Elements(space.get(), &rank, nullptr);
  if (n < 0 || rank > 1) Fail(what, "not a string or a list of strings");
  std::vector<std::string> out;
  const htri_t variable = H5Tis_variable_str(type.get());
  if (variable < 0) Fail(what, "cannot read (corrupt file?)");
  if (variable > 0) {
    Handle mem = VariableString();
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));  // HDF5 does not convert charsets
    std::vector<char*> ptr(static_cast<size_t>(n), nullptr);
    if (n > 0 && H5Aread(a.get(), mem.get(), ptr.data()) < 0) Fail(what, "cannot read (corrupt file?)");
    for (char* p : ptr) out.emplace_back(p ? p : "");
    if (n > 0) H5Dvlen_reclaim(mem.get(), space.get(), H5P_DEFAULT, ptr.data());
  } else {
    const size_t len = H5Tget_size(type.get());
    if (len == 0 || len > (size_t(1) << 24)) Fail(what, "string length out of range");
    Handle mem(H5Tcopy(H5T_C_S1), H5Tclose);
    H5Tset_size(mem.get(), len);
    H5Tset_strpad(mem.get(), H5T_STR_NULLPAD);
    H5Tset_cset(mem.get(), H5Tget_cset(type.get()));
    std::vector<char> buf(len * static_cast<size_t>(n) + 1, '\0');
    if (n > 0 && H5Aread(a.get(), mem.get(), buf.data()) < 0) Fail(what, "cannot read (corrupt file?)");
    for (long long k = 0; k < n; ++k) {
      const char* p = buf.data() + len * static_cast<size_t>(k);
      out.emplace_back(p, strnlen(p, len));
    }
  }
  return out;
}

std::string File::ReadString(const std::string& obj, const std::string& name) const {
  if (HasAttribute(obj, name) && KindOfAttribute(obj, name) != AttributeKind::kString)
    Fail(AttrName(obj, name), "not a single string");
  const auto v = ReadStrings(obj, name);
  return v.front();
}

double File::ReadDouble(const std::string& obj, const std::string& name) const {
  const std::string what = AttrName(obj, name);
  const AttributeKind kind = KindOfAttribute(obj, name);
  if (kind != AttributeKind::kFloat && kind != AttributeKind::kInteger) Fail(what, "not a number");
  Handle a = OpenAttribute(obj, name);
  double v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_DOUBLE, &v) < 0) Fail(what, "cannot read (corrupt file?)");
  return v;
}

long long File::ReadInteger(const std::string& obj, const std::string& name) const {
  const std::string what = AttrName(obj, name);
  if (KindOfAttribute(obj, name) != AttributeKind::kInteger) Fail(what, "not an integer");
  Handle a = OpenAttribute(obj, name);
  long long v = 0;
  if (H5Aread(a.get(), H5T_NATIVE_LLONG, &v) < 0) Fail(what, "cannot read (out of range or corrupt)");
  return v;
}

Handle File::CreateAttribute(const std::string& obj, const std::string& name, hid_t type,
                             hid_t space) {
  Handle a(H5Acreate_by_name(file_.get(), obj.c_str(), name.c_str(), type, space, H5P_DEFAULT,
                             H5P_DEFAULT, H5P_DEFAULT),
           H5Aclose);
  if (!a.valid()) Fail(AttrName(obj, name), "cannot create");
  return a;
}

// Strings are written fixed-length (null-padded UTF-8): HDF5 1.10 can loop
// forever on a corrupted global heap, which only variable-length strings use.
void File::WriteStrings(const std::string& obj, const std::string& name,
                        const std::vector<std::string>& values, bool scalar) {
  size_t len = 1;
  for (const auto& v : values) len = std::max(len, v.size());
  Handle type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), len);
  H5Tset_strpad(type.get(), H5T_STR_NULLPAD);
  H5Tset_cset(type.get(), H5T_CSET_UTF8);
  const hsize_t n = values.size();
  Handle space(scalar ? H5Screate(H5S_SCALAR) : H5Screate_simple(1, &n, nullptr), H5Sclose);
  Handle a = CreateAttribute(obj, name, type.get(), space.get());
  std::vector<char> buf(len * std::max<size_t>(values.size(), 1), '\0');
  for (size_t k = 0; k < values.size(); ++k) std::memcpy(buf.data() + k * len, values[k].data(), values[k].size());
  if ((scalar || n > 0) && H5Awrite(a.get(), type.get(), buf.data()) < 0)
    Fail(AttrName(obj, name), "cannot write");
}

void File::WriteString(const std::string& obj, const std::string& name, const std::string& value) {
  WriteStrings(obj, name, {value}, true);
}

void File::WriteStrings(const std::string& obj, const std::string& name,
                        const std::vector<std::string>& values) {
  WriteStrings(obj, name, values, false);
}

void File::WriteDouble(const std::string& obj, const std::string& name, double value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a = CreateAttribute(obj, name, H5T_IEEE_F64LE, space.get());
  if (H5Awrite(a.get(), H5T_NATIVE_DOUBLE, &value) < 0) Fail(AttrName(obj, name), "cannot write");
}

void File::WriteInteger(const std::string& obj, const std::string& name, int value) {
  Handle space(H5Screate(H5S_SCALAR), H5Sclose);
  Handle a = CreateAttribute(obj, name, H5T_STD_I32LE, space.get());
  if (H5Awrite(a.get(), H5T_NATIVE_INT, &value) < 0) Fail(AttrName(obj, name), "cannot write");
}

void File::CreateGroup(const std::string& group) {
  Handle g(H5Gcreate2(file_.get(), group.c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT), H5Gclose);
  if (!g.valid()) Fail(group, "cannot create group");
}

std::vector<hsize_t> File::Shape(const std::string& obj) const {
  Handle o = OpenObject(obj);
  if (H5Iget_type(o.get()) != H5I_DATASET) Fail(obj, "not a dataset");
  Handle space(H5Dget_space(o.get()), H5Sclose);
  if (!space.valid()) Fail(obj, "cannot read the shape (corrupt file?)");
  int rank = 0;
  std::vector<hsize_t> dims;
  if (Elements(space.get(), &rank, &dims) < 0) Fail(obj, "invalid or too large shape");
  return dims;
}

namespace {

// Opens a dataset of rank 1 or 2 with type class `cls` and returns it with
// its dims (rank-1 datasets get dims {n, 1}).
Handle OpenTyped(const File& f, hid_t file, const std::string& obj, H5T_class_t cls, size_t size,
                 const char* type_name, hsize_t* rows, hsize_t* cols) {
  const std::vector<hsize_t> dims = f.Shape(obj);
  if (dims.empty() || dims.size() > 2)
    f.Fail(obj, "rank " + std::to_string(dims.size()) + ", expected 1 or 2");
  Handle d(H5Dopen2(file, obj.c_str(), H5P_DEFAULT), H5Dclose);
  if (!d.valid()) f.Fail(obj, "cannot open (corrupt file?)");
  Handle type(H5Dget_type(d.get()), H5Tclose);
  if (!type.valid() || H5Tget_class(type.get()) != cls || (size && H5Tget_size(type.get()) != size))
    f.Fail(obj, std::string("wrong data type, expected ") + type_name);
  *rows = dims[0];
  *cols = dims.size() == 2 ? dims[1] : 1;
  return d;
}

}  // namespace

Eigen::MatrixXd File::ReadDoubles(const std::string& obj) const {
  hsize_t rows = 0, cols = 0;
  Handle d = OpenTyped(*this, file_.get(), obj, H5T_FLOAT, 8, "float64", &rows, &cols);
  RowMajor m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  if (m.size() && H5Dread(d.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.data()) < 0)
    Fail(obj, "cannot read the data (truncated or corrupt file)");
  return m;
}

Eigen::MatrixXd File::ReadDoubleRows(const std::string& obj, hsize_t begin, hsize_t end) const {
  hsize_t rows = 0, cols = 0;
  Handle d = OpenTyped(*this, file_.get(), obj, H5T_FLOAT, 8, "float64", &rows, &cols);
  if (begin > end || end > rows)
    Fail(obj, "rows [" + std::to_string(begin) + ", " + std::to_string(end) + ") outside the " +
                  std::to_string(rows) + " rows of the dataset");
  RowMajor m(static_cast<Eigen::Index>(end - begin), static_cast<Eigen::Index>(cols));
  if (m.size() == 0) return m;
  const int rank = static_cast<int>(Shape(obj).size());
  Handle file_space(H5Dget_space(d.get()), H5Sclose);
  const hsize_t start[2] = {begin, 0}, count[2] = {end - begin, cols};
  Handle mem_space(H5Screate_simple(rank, count, nullptr), H5Sclose);
  if (!file_space.valid() || !mem_space.valid() ||
      H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr) < 0 ||
      H5Dread(d.get(), H5T_NATIVE_DOUBLE, mem_space.get(), file_space.get(), H5P_DEFAULT, m.data()) < 0)
    Fail(obj, "cannot read rows [" + std::to_string(begin) + ", " + std::to_string(end) +
                  ") (truncated or corrupt file)");
  return m;
}

IntMatrix File::ReadIntegers(const std::string& obj) const {
  hsize_t rows = 0, cols = 0;
  Handle d = OpenTyped(*this, file_.get(), obj, H5T_INTEGER, 0, "an integer type", &rows, &cols);
  IntRowMajor m(static_cast<Eigen::Index>(rows), static_cast<Eigen::Index>(cols));
  if (m.size() && H5Dread(d.get(), H5T_NATIVE_INT, H5S_ALL, H5S_ALL, H5P_DEFAULT, m.data()) < 0)
    Fail(obj, "cannot read the data (out of range, truncated or corrupt)");
  return m;
}

void File::WriteDataset(const std::string& obj, hid_t file_type, hid_t mem_type, const void* data,
                        int rank, Eigen::Index rows, Eigen::Index cols) {
  const hsize_t dims[2] = {static_cast<hsize_t>(rows), static_cast<hsize_t>(cols)};
  Handle space(H5Screate_simple(rank, dims, nullptr), H5Sclose);
  Handle d(H5Dcreate2(file_.get(), obj.c_str(), file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT,
                      H5P_DEFAULT),
           H5Dclose);
  if (!d.valid()) Fail(obj, "cannot create dataset");
  if (rows * cols > 0 && H5Dwrite(d.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data) < 0)
    Fail(obj, "cannot write dataset");
}

void File::WriteDoubles(const std::string& obj, const Eigen::MatrixXd& m, int rank) {
  HSH_CHECK(rank == 2 || (rank == 1 && m.cols() == 1), "rank-1 datasets take one column");
  const RowMajor rm = m;
  WriteDataset(obj, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, rm.data(), rank, m.rows(), m.cols());
}

void File::WriteIntegers(const std::string& obj, const IntMatrix& m, int rank) {
  HSH_CHECK(rank == 2 || (rank == 1 && m.cols() == 1), "rank-1 datasets take one column");
  const IntRowMajor rm = m;
  WriteDataset(obj, H5T_STD_I32LE, H5T_NATIVE_INT, rm.data(), rank, m.rows(), m.cols());
}

void WriteAtomically(const std::string& path, const std::function<void(File&)>& fill) {
  const std::string target = internal::AtomicOutputTarget(path);
  const std::string tmp = internal::TemporaryNameFor(target);
  try {
    File f = File::Create(tmp, path);
    fill(f);
    f.Close();
  } catch (...) {
    std::remove(tmp.c_str());
    throw;
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw hsh::Error(path + ": cannot rename the temporary output into place");
  }
}

void CheckFormat(const File& f, const std::string& format, int version) {
  if (!f.HasAttribute("/", "format"))
    f.Fail("attribute format", "missing (not a " + format + " file)");
  if (f.KindOfAttribute("/", "format") != AttributeKind::kString)
    f.Fail("attribute format", "not a string");
  const std::string found = f.ReadString("/", "format");
  if (found != format) f.Fail("attribute format", "'" + found + "', expected '" + format + "'");
  const long long v = f.ReadInteger("/", "format_version");
  if (v != version)
    f.Fail("attribute format_version",
           std::to_string(v) + ", only version " + std::to_string(version) + " is supported");
}

void WriteFormat(File& f, const std::string& format, int version) {
  f.WriteString("/", "format", format);
  f.WriteInteger("/", "format_version", version);
}

bool HasHdf5Signature(const std::string& path) {
  static const unsigned char kSignature[8] = {0x89, 'H', 'D', 'F', '\r', '\n', 0x1a, '\n'};
  std::ifstream in(path, std::ios::binary);
  unsigned char buf[8] = {};
  if (!in.read(reinterpret_cast<char*>(buf), 8)) return false;
  return std::memcmp(buf, kSignature, 8) == 0;
}

}  // namespace hshfit::h5
