#include "csv_table.h"

#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <sstream>

#include "errors.h"

namespace suff {

namespace {

std::vector<std::string> split(const std::string& line) {
  std::vector<std::string> v;
  size_t from = 0;
  while (true) {
    size_t comma = line.find(',', from);
    v.push_back(line.substr(from, comma == std::string::npos ? std::string::npos : comma - from));
    if (comma == std::string::npos) return v;
    from = comma + 1;
  }
}

std::string strip_cr(std::string line) {
  if (!line.empty() && line.back() == '\r') line.pop_back();
  return line;
}

std::string slurp(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the CSV file");
  std::ostringstream o;
  o << f.rdbuf();
  return o.str();
}

}  // namespace

bool parse_number(const std::string& s, double& value) {
  if (s.empty() || std::isspace(static_cast<unsigned char>(s.front()))) return false;
  if (s == "inf" || s == "+inf") { value = INFINITY; return true; }
  if (s == "-inf") { value = -INFINITY; return true; }
  for (char c : s)  // digits, sign, point, exponent only: no hex, nan or words
    if (!(std::isdigit(static_cast<unsigned char>(c)) || c == '-' || c == '+' || c == '.' || c == 'e' || c == 'E'))
      return false;
  errno = 0;
  char* end = nullptr;
  const double v = std::strtod(s.c_str(), &end);
  if (end != s.c_str() + s.size() || (errno == ERANGE && std::fabs(v) > 1)) return false;
  value = v;
  return true;
}

CsvTable CsvTable::parse(const std::string& text, const std::string& origin) {
  CsvTable t;
  t.origin_ = origin;
  std::istringstream in(text);
  std::string line;
  if (!std::getline(in, line) || strip_cr(line).empty()) throw InputError(origin + ": empty CSV file (no header line)");
  t.columns_ = split(strip_cr(line));
  for (size_t a = 0; a < t.columns_.size(); ++a) {
    if (t.columns_[a].empty()) throw InputError(origin + ": header: column " + std::to_string(a + 1) + " has no name");
    for (size_t b = 0; b < a; ++b)
      if (t.columns_[a] == t.columns_[b]) throw InputError(origin + ": header: column " + t.columns_[a] + " appears twice");
  }
  for (size_t row = 1; std::getline(in, line); ++row) {
    line = strip_cr(line);
    if (line.empty()) {
      if (in.peek() == EOF) break;
      throw InputError(origin + ": row " + std::to_string(row) + " is blank");
    }
    auto cells = split(line);
    if (cells.size() != t.columns_.size())
      throw InputError(origin + ": row " + std::to_string(row) + " has " + std::to_string(cells.size()) +
                       " cells, the header " + std::to_string(t.columns_.size()));
    t.cells_.push_back(std::move(cells));
  }
  return t;
}

CsvTable CsvTable::read(const std::string& path) { return parse(slurp(path), path); }

bool CsvTable::has(const std::string& column) const {
  for (const auto& c : columns_)
    if (c == column) return true;
  return false;
}

size_t CsvTable::index(const std::string& column) const {
  for (size_t k = 0; k < columns_.size(); ++k)
    if (columns_[k] == column) return k;
  std::string all;
  for (const auto& c : columns_) all += (all.empty() ? "" : ", ") + c;
  throw InputError(origin_ + ": no column " + column + " (columns: " + all + ")");
}

void CsvTable::check_row(size_t row) const {
  if (row >= cells_.size())
    throw InputError(origin_ + ": no row " + std::to_string(row + 1) + " (" + std::to_string(cells_.size()) +
                     " rows)");
}

const std::string& CsvTable::text(size_t row, const std::string& column) const {
  const size_t c = index(column);
  check_row(row);
  return cells_[row][c];
}

bool CsvTable::blank(size_t row, const std::string& column) const { return text(row, column).empty(); }

double CsvTable::number(size_t row, const std::string& column) const {
  const std::string& s = text(row, column);
  double v = 0;
  if (!parse_number(s, v))
    throw InputError(origin_ + ": row " + std::to_string(row + 1) + ", column " + column + ": not a number: '" + s +
                     "'");
  return v;
}

std::vector<std::string> CsvTable::texts(const std::string& column) const {
  const size_t c = index(column);
  std::vector<std::string> v;
  for (const auto& r : cells_) v.push_back(r[c]);
  return v;
}

std::vector<double> CsvTable::numbers(const std::string& column) const {
  std::vector<double> v;
  for (size_t r = 0; r < cells_.size(); ++r) v.push_back(number(r, column));
  return v;
}

std::vector<std::string> csv_header(const std::string& path) {
  std::ifstream f(path, std::ios::binary);
  if (!f) throw InputError(path + ": cannot open the CSV file");
  std::string line;
  if (!std::getline(f, line) || strip_cr(line).empty()) throw InputError(path + ": empty CSV file (no header line)");
  return split(strip_cr(line));
}

}  // namespace suff
