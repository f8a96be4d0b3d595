// A numeric CSV table with a header row: the common ground of every text
// importer. Comma-separated (spaces around fields allowed), '#' lines and
// blank lines skipped, a UTF-8 byte order mark before the header ignored,
// column names unique, every data field a finite or non-finite number
// ("nan", "inf" parse; importers decide whether they are allowed). Parsing
// is linear in the file size (column lookups are hashed), so a header of a
// million columns reads in about a second.
#pragma once

#include <Eigen/Core>
#include <string>
#include <unordered_map>
#include <vector>

namespace hshfit {

struct CsvTable {
  std::string path;
  std::vector<std::string> header;  // trimmed column names
  Eigen::MatrixXd data;             // rows x columns
  std::vector<int> line;            // 1-based source line of each row

  // Column index by name; throws hsh::Error naming the file and the missing
  // column, listing (the start of) the header.
  int Column(const std::string& name) const;
  bool HasColumn(const std::string& name) const;

  std::unordered_map<std::string, int> index;  // header name -> column (filled by the readers)
};

// Reads `path`; throws hsh::Error "<path>:<line>: ..." on a field that is not
// a number, a row with the wrong number of fields, a repeated column name, or
// an empty file (and "<path>: ..." when it is a directory or unreadable).
CsvTable ReadCsvTable(const std::string& path);
// Same from text already in memory (`path` only names it in messages).
CsvTable ParseCsvTable(const std::string& text, const std::string& path);

// Header + rows as CSV text with 17 significant digits (round-trips doubles).
std::string FormatCsvTable(const std::vector<std::string>& header, const Eigen::MatrixXd& data);

// Writes FormatCsvTable(header, data), atomically (temporary
// file, rename on success).
void WriteCsvTable(const std::string& path, const std::vector<std::string>& header,
                   const Eigen::MatrixXd& data);

// Writes `contents` to `path` through a temporary file in the same directory
// and a rename, so `path` is either untouched or complete.
void WriteFileAtomically(const std::string& path, const std::string& contents);

}  // namespace hshfit
