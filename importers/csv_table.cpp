#include "importers/csv_table.hpp"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

namespace glint::importers {

bool splitCsvLine(const std::string& line, std::vector<std::string>* fields) {
  fields->clear();
  std::string cur;
  bool quoted = false;
  for (size_t k = 0; k < line.size(); ++k) {
    const char c = line[k];
    if (quoted) {
      if (c == '"' && k + 1 < line.size() && line[k + 1] == '"') {
        cur += '"';
        ++k;
      } else if (c == '"') {
        quoted = false;
      } else {
        cur += c;
      }
    } else if (c == '"') {
      quoted = true;
    } else if (c == ',') {
      fields->push_back(cur);
      cur.clear();
    } else if (c != '\r') {
      cur += c;
    }
  }
  fields->push_back(cur);
  return !quoted;
}

bool parseFinite(const std::string& text, double* value) {
  const char* s = text.c_str();
  while (*s == ' ' || *s == '\t') ++s;
  if (*s == '\0') return false;
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(s, &end);
  if (end == s || errno == ERANGE) return false;
  while (*end == ' ' || *end == '\t') ++end;
  if (*end != '\0' || !std::isfinite(v)) return false;
  *value = v;
  return true;
}

CsvTable::CsvTable(const std::string& path, const std::vector<std::string>& required) : path_(path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw ImportError(path + ": cannot open");
  std::string line;
  if (!std::getline(in, line)) throw ImportError(path + ":1: empty file (no header)");
  std::vector<std::string> header;
  if (!splitCsvLine(line, &header)) throw ImportError(path + ":1: unterminated quote in the header");
  for (size_t k = 0; k < header.size(); ++k) column_.emplace(header[k], k);
  for (const auto& name : required)
    if (!column_.count(name)) throw ImportError(path + ":1: no column '" + name + "' in the header");
  int line_no = 1;
  std::vector<std::string> fields;
  while (std::getline(in, line)) {
    ++line_no;
    if (line.empty() || line == "\r") {
      if (in.peek() == EOF) break;  // a final newline
      throw ImportError(path + ":" + std::to_string(line_no) + ": empty line");
    }
    if (!splitCsvLine(line, &fields))
      throw ImportError(path + ":" + std::to_string(line_no) + ": unterminated quote (truncated line?)");
    if (fields.size() != header.size())
      throw ImportError(path + ":" + std::to_string(line_no) + ": " + std::to_string(fields.size()) +
                        " fields, the header has " + std::to_string(header.size()) + " (truncated or wrong columns)");
    rows_.push_back(fields);
  }
}

const std::string& CsvTable::text(size_t row, const std::string& name) const {
  return rows_.at(row).at(column_.at(name));
}

std::string CsvTable::where(size_t row) const { return path_ + ":" + std::to_string(lineOf(row)) + ": "; }

double CsvTable::number(size_t row, const std::string& name, double lo, double hi) const {
  const std::string& t = text(row, name);
  double v = 0;
  if (!parseFinite(t, &v)) throw ImportError(where(row) + "column '" + name + "': '" + t + "' is not a finite number");
  if (v < lo || v > hi) {
    std::ostringstream os;
    os << where(row) << "column '" << name << "': " << t << " is out of [" << lo << ", " << hi << "]";
    throw ImportError(os.str());
  }
  return v;
}

}  // namespace glint::importers
