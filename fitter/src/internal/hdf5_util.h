// Private: the small part of the HDF5 C API that the measurement and model
// files need, wrapped so that
// - every handle is closed by RAII (Handle),
// - HDF5's own error stack printing is switched off (H5Eset_auto), and
// - every failure becomes one hsh::Error "<file>: <object>: <problem>".
//
// Arrays are row-major in the file (HDF5's layout): a dataset [R, C] is read
// into and written from Eigen matrices with element (r, c) = file[r][c].
// HDF5 headers stay out of the public headers: only this file includes them.
#pragma once

// The tests include this header to build malformed files; they do not get
// HDF5's include directory, hence the Debian/Ubuntu location as a fallback.
#if __has_include(<hdf5.h>)
#include <hdf5.h>
#else
#include <hdf5/serial/hdf5.h>
#endif

#include <Eigen/Core>
#include <functional>
#include <string>
#include <vector>

namespace hshfit::h5 {

// Owns one HDF5 identifier and closes it with the matching H5*close.
class Handle {
 public:
  using Closer = herr_t (*)(hid_t);
  Handle() = default;
  Handle(hid_t id, Closer close) : id_(id), close_(close) {}
  Handle(const Handle&) = delete;
  Handle& operator=(const Handle&) = delete;
  Handle(Handle&& o) noexcept : id_(o.id_), close_(o.close_) { o.id_ = -1; }
  Handle& operator=(Handle&& o) noexcept;
  ~Handle() { Reset(); }

  hid_t get() const { return id_; }
  bool valid() const { return id_ >= 0; }
  // Closes now; returns false if HDF5 reported an error while closing (for
  // files: data not flushed).
  bool Reset();

 private:
  hid_t id_ = -1;
  Closer close_ = nullptr;
};

// What an attribute holds, as far as the file formats care.
enum class AttributeKind { kString, kStringArray, kFloat, kInteger, kOther };

// An open HDF5 file plus its path, for messages. Object names are absolute
// paths inside the file ("/" is the root group, "/samples/value" a dataset).
class File {
 public:
  // Opens an existing file read-only; throws "<path>: cannot open ..." or
  // "<path>: not an HDF5 file (or truncated/corrupt)".
  static File OpenRead(const std::string& path);
  // Creates (truncates) a file for writing; messages name `display`
  // (the final path of an atomic write) when given.
  static File Create(const std::string& path, const std::string& display = "");

  const std::string& path() const { return path_; }
  // Closes the file, flushing it; throws on failure.
  void Close();

  // --- attributes of the object `obj` ---
  bool HasAttribute(const std::string& obj, const std::string& name) const;
  std::vector<std::string> AttributeNames(const std::string& obj) const;
  AttributeKind KindOfAttribute(const std::string& obj, const std::string& name) const;
  // Readers throw "<file>: <obj> attribute <name>: missing / not a ..." .
  std::string ReadString(const std::string& obj, const std::string& name) const;
  std::vector<std::string> ReadStrings(const std::string& obj, const std::string& name) const;
  double ReadDouble(const std::string& obj, const std::string& name) const;
  long long ReadInteger(const std::string& obj, const std::string& name) const;

  void WriteString(const std::string& obj, const std::string& name, const std::string& value);
  void WriteStrings(const std::string& obj, const std::string& name,
                    const std::vector<std::string>& values);
  void WriteDouble(const std::string& obj, const std::string& name, double value);
  void WriteInteger(const std::string& obj, const std::string& name, int value);

  // --- datasets ---
  bool HasObject(const std::string& obj) const;
  void CreateGroup(const std::string& group);
  // Shape of a dataset; throws if `obj` is missing or not a dataset.
  std::vector<hsize_t> Shape(const std::string& obj) const;
  // Reads a float64 dataset of rank 1 (as a column) or 2; throws naming the
  // dataset when it is missing, not float64, or of another rank.
  Eigen::MatrixXd ReadDoubles(const std::string& obj) const;
  // Rows [begin, end) of the same (a hyperslab read: only those rows are
  // read from the file); throws when the range is outside the dataset.
  Eigen::MatrixXd ReadDoubleRows(const std::string& obj, hsize_t begin, hsize_t end) const;
  // Reads an integer dataset of rank 1 or 2 into int (range-checked).
  Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic> ReadIntegers(const std::string& obj) const;
  // Writes `m` as float64 [rows] when `rank` is 1 (m must be one column) or
  // [rows, cols] when `rank` is 2.
  void WriteDoubles(const std::string& obj, const Eigen::MatrixXd& m, int rank);
  // Writes `m` as int32, of rank 1 or 2 as WriteDoubles.
  void WriteIntegers(const std::string& obj, const Eigen::Matrix<int, Eigen::Dynamic, Eigen::Dynamic>& m,
                     int rank = 2);

  // "<file>: <obj>: <what>" as an hsh::Error.
  [[noreturn]] void Fail(const std::string& obj, const std::string& what) const;

 private:
  File(std::string path, Handle file) : path_(std::move(path)), file_(std::move(file)) {}
  Handle OpenObject(const std::string& obj) const;
  Handle OpenAttribute(const std::string& obj, const std::string& name) const;
  Handle CreateAttribute(const std::string& obj, const std::string& name, hid_t type, hid_t space);
  void WriteStrings(const std::string& obj, const std::string& name,
                    const std::vector<std::string>& values, bool scalar);
  void WriteDataset(const std::string& obj, hid_t file_type, hid_t mem_type, const void* data,
                    int rank, Eigen::Index rows, Eigen::Index cols);
  std::string AttrName(const std::string& obj, const std::string& name) const;

  std::string path_;
  Handle file_;
};

// Writes an HDF5 file atomically: `fill` writes into a file created under a
// temporary name in the directory of `path`; on success the file is closed
// and renamed to `path`; on any exception the temporary file is removed,
// `path` is untouched, and the exception propagates.
void WriteAtomically(const std::string& path, const std::function<void(File&)>& fill);

// The root attributes format (string) and format_version (int32) that both
// hshfit file kinds carry: CheckFormat throws naming the attribute when they
// are missing or differ from `format` / `version`.
void CheckFormat(const File& f, const std::string& format, int version);
void WriteFormat(File& f, const std::string& format, int version);

// True if the file starts with the HDF5 signature (at offset 0; user blocks
// are not supported).
bool HasHdf5Signature(const std::string& path);

}  // namespace hshfit::h5
