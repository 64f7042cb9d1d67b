// A strict CSV reader for the dataset importers: a header naming the columns, then rows with
// exactly as many fields. Every problem is an ImportError naming the file and the line (1-based,
// the header is line 1). Fields may be double-quoted ("(11, 2)"); a quote inside is doubled.
// Numbers must parse completely and be finite. No LCM, no Eigen.
#pragma once

#include <cstddef>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace glint::importers {

// Bad input: the message names the file and line, e.g. "odom.csv:17: column 'vx_body': 'abc' is not a number".
class ImportError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Splits one CSV line into fields (quotes removed). Returns false on an unterminated quote.
bool splitCsvLine(const std::string& line, std::vector<std::string>* fields);

class CsvTable {
 public:
  // Reads the whole file; the header must contain every column in `required` (others are
  // allowed and ignored). Throws ImportError for a missing file, a missing column, an empty
  // file or a row whose field count differs from the header's (a truncated last line included).
  CsvTable(const std::string& path, const std::vector<std::string>& required);

  size_t rows() const { return rows_.size(); }
  const std::string& path() const { return path_; }
  int lineOf(size_t row) const { return static_cast<int>(row) + 2; }  // header = line 1
  // The text of column `name` in row `row` (name must be a header column).
  const std::string& text(size_t row, const std::string& name) const;
  // The number in that field: finite and within [lo, hi], else ImportError naming file:line, column, value.
  double number(size_t row, const std::string& name, double lo, double hi) const;
  // "file:line: " for messages about row `row`.
  std::string where(size_t row) const;

 private:
  std::string path_;
  std::map<std::string, size_t> column_;
  std::vector<std::vector<std::string>> rows_;
};

// Parses a number that must fill the whole string (spaces around allowed) and be finite.
bool parseFinite(const std::string& text, double* value);

}  // namespace glint::importers
