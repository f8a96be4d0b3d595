#include "hshfit/csv_table.h"

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "hsh/error.h"
#include "internal/import_util.h"
#include "internal/output_target.h"

namespace hshfit {
namespace {

std::string Trim(const std::string& s) {
  size_t b = 0, e = s.size();
  while (b < e && (s[b] == ' ' || s[b] == '\t' || s[b] == '\r' || s[b] == '"')) ++b;
  while (e > b && (s[e - 1] == ' ' || s[e - 1] == '\t' || s[e - 1] == '\r' || s[e - 1] == '"')) --e;
  return s.substr(b, e - b);
}

std::vector<std::string> Split(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  std::istringstream is(line);
  while (std::getline(is, field, ',')) out.push_back(Trim(field));
  if (!line.empty() && line.back() == ',') out.push_back("");
  return out;
}

bool ParseNumber(const std::string& s, double* v) {
  if (s.empty()) return false;
  const char* begin = s.c_str();
  char* end = nullptr;
  errno = 0;
  *v = std::strtod(begin, &end);
  return end == begin + s.size();
}

}  // namespace

int CsvTable::Column(const std::string& name) const {
  const auto it = index.find(name);
  if (it != index.end()) return it->second;
  // The header as read (a byte order mark or quotes the reader did not
  // strip would show here), capped so that a huge header stays one line.
  constexpr size_t kListed = 12;
  std::string all;
  for (size_t c = 0; c < header.size() && c < kListed; ++c)
    all += (c ? ", " : "") + internal::Excerpt(header[c]);
  if (header.size() > kListed) all += ", ... (" + std::to_string(header.size()) + " columns)";
  throw hsh::Error(path + ": missing column '" + name + "' (header: " + all + ")");
}

bool CsvTable::HasColumn(const std::string& name) const { return index.count(name) > 0; }

CsvTable ParseCsvTable(const std::string& text, const std::string& path) {
  CsvTable t;
  t.path = path;
  // A UTF-8 byte order mark (editors on Windows write one) is no part of
  // the first column's name.
  constexpr char kBom[] = "\xEF\xBB\xBF";
  std::istringstream is(text.compare(0, 3, kBom) == 0 ? text.substr(3) : text);
  std::string raw;
  int lineno = 0;
  std::vector<std::vector<double>> rows;
  while (std::getline(is, raw)) {
    ++lineno;
    const std::string line = Trim(raw);
    if (line.empty() || line[0] == '#') continue;
    auto fields = Split(line);
    if (t.header.empty()) {
      t.header = fields;
      t.index.reserve(fields.size());
      for (size_t c = 0; c < t.header.size(); ++c) {
        const std::string& h = t.header[c];
        if (h.empty()) throw hsh::Error(path + ":" + std::to_string(lineno) + ": empty column name in header");
        const auto [it, fresh] = t.index.emplace(h, static_cast<int>(c));
        if (!fresh)
          throw hsh::Error(path + ":" + std::to_string(lineno) + ": column '" + internal::Excerpt(h) +
                           "' appears twice in the header (columns " + std::to_string(it->second + 1) + " and " +
                           std::to_string(c + 1) + ")");
      }
      continue;
    }
    if (fields.size() != t.header.size()) {
      throw hsh::Error(path + ":" + std::to_string(lineno) + ": " + std::to_string(fields.size()) +
                       " fields, the header has " + std::to_string(t.header.size()));
    }
    std::vector<double> row(fields.size());
    for (size_t c = 0; c < fields.size(); ++c) {
      if (!ParseNumber(fields[c], &row[c])) {
        throw hsh::Error(path + ":" + std::to_string(lineno) + ": column '" + internal::Excerpt(t.header[c]) +
                         "': '" + internal::Excerpt(fields[c]) + "' is not a number");
      }
    }
    rows.push_back(std::move(row));
    t.line.push_back(lineno);
  }
  if (t.header.empty()) throw hsh::Error(path + ": empty file (no header row)");
  if (rows.empty()) throw hsh::Error(path + ": no data rows after the header");
  t.data.resize(static_cast<Eigen::Index>(rows.size()), static_cast<Eigen::Index>(t.header.size()));
  for (size_t r = 0; r < rows.size(); ++r)
    for (size_t c = 0; c < rows[r].size(); ++c) t.data(r, c) = rows[r][c];
  return t;
}

CsvTable ReadCsvTable(const std::string& path) {
  std::ifstream in = internal::OpenForReading(path);
  std::ostringstream ss;
  ss << in.rdbuf();
  return ParseCsvTable(ss.str(), path);
}

void WriteFileAtomically(const std::string& path, const std::string& contents) {
  const std::string target = internal::AtomicOutputTarget(path);
  const std::string tmp = internal::TemporaryNameFor(target);
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) throw hsh::Error(path + ": cannot create output file");
    out << contents;
    out.flush();
    if (!out) {
      std::remove(tmp.c_str());
      throw hsh::Error(path + ": write failed");
    }
  }
  if (std::rename(tmp.c_str(), target.c_str()) != 0) {
    std::remove(tmp.c_str());
    throw hsh::Error(path + ": cannot rename the temporary output into place");
  }
}

std::string FormatCsvTable(const std::vector<std::string>& header, const Eigen::MatrixXd& data) {
  HSH_CHECK(static_cast<Eigen::Index>(header.size()) == data.cols(), "header/column mismatch");
  std::ostringstream os;
  os.precision(17);
  for (size_t c = 0; c < header.size(); ++c) os << (c ? "," : "") << header[c];
  os << "\n";
  for (Eigen::Index r = 0; r < data.rows(); ++r) {
    for (Eigen::Index c = 0; c < data.cols(); ++c) os << (c ? "," : "") << data(r, c);
    os << "\n";
  }
  return os.str();
}

void WriteCsvTable(const std::string& path, const std::vector<std::string>& header,
                   const Eigen::MatrixXd& data) {
  WriteFileAtomically(path, FormatCsvTable(header, data));
}

}  // namespace hshfit
