// Named-column CSV tables (analysis layer): the tables that `analyse` and the pipelines write, read
// back by column name. The format is the one our writers produce: a header line of column names,
// then one line per row, cells separated by commas, no quoting (writers replace commas in labels),
// '\n' or "\r\n" line ends, no blank lines except a final newline.
//
// Numbers are parsed strictly: the whole cell must be a decimal or exponent number (or inf/-inf);
// an empty cell, "nan", trailing characters or spaces are errors naming the file, the data row
// (1-based, the header is row 0) and the column. Missing files, a missing header, rows with more or
// fewer cells than the header and duplicate column names are InputError (exit code 3) too.
#pragma once
#include <string>
#include <vector>

namespace suff {

class CsvTable {
 public:
  // Parse `text`; `origin` (a file name) is used in every error message.
  static CsvTable parse(const std::string& text, const std::string& origin);
  static CsvTable read(const std::string& path);

  const std::string& origin() const { return origin_; }
  const std::vector<std::string>& columns() const { return columns_; }
  size_t rows() const { return cells_.size(); }
  bool has(const std::string& column) const;
  // 0-based index of the column; InputError "<file>: no column <name> (columns: a, b, ...)".
  size_t index(const std::string& column) const;

  // Cell of data row `row` (0-based) as text / as a strictly parsed number.
  const std::string& text(size_t row, const std::string& column) const;
  double number(size_t row, const std::string& column) const;
  // True if the cell is empty (an optional value left blank).
  bool blank(size_t row, const std::string& column) const;
  // The whole column.
  std::vector<std::string> texts(const std::string& column) const;
  std::vector<double> numbers(const std::string& column) const;

 private:
  std::string origin_;
  std::vector<std::string> columns_;
  std::vector<std::vector<std::string>> cells_;
  void check_row(size_t row) const;
};

// Strict number parsing as CsvTable::number does; false if `s` is not a number.
bool parse_number(const std::string& s, double& value);

// The header line of a CSV file (its column names); InputError if the file cannot be read.
std::vector<std::string> csv_header(const std::string& path);

}  // namespace suff
