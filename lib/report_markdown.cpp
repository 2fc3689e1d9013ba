#include "report_markdown.h"

#include <cctype>
#include <cstdio>
#include <sstream>

namespace suff {

namespace {
// -?[0-9.]+([eE][-+]?[0-9]+)? with a point or an exponent
bool decimal_with_point(const std::string& v) {
  size_t i = 0;
  if (i < v.size() && v[i] == '-') ++i;
  const size_t mantissa = i;
  while (i < v.size() && (std::isdigit(static_cast<unsigned char>(v[i])) || v[i] == '.')) ++i;
  if (i == mantissa) return false;
  bool marked = v.find('.', mantissa) < i;
  if (i < v.size() && (v[i] == 'e' || v[i] == 'E')) {
    marked = true;
    ++i;
    if (i < v.size() && (v[i] == '-' || v[i] == '+')) ++i;
    const size_t digits = i;
    while (i < v.size() && std::isdigit(static_cast<unsigned char>(v[i]))) ++i;
    if (i == digits) return false;
  }
  return i == v.size() && marked;
}
}  // namespace

std::string fmt_g(double v, int digits) {
  char b[64];
  std::snprintf(b, sizeof b, "%.*g", digits, v);
  return b;
}

std::string pct(double ratio) { return fmt_g(100 * ratio, 3) + " %"; }

std::string md_table(const CsvTable& t) {
  std::ostringstream o;
  o << "|";
  for (const auto& c : t.columns()) o << " " << c << " |";
  o << "\n|";
  for (size_t k = 0; k < t.columns().size(); ++k) o << "---|";
  o << "\n";
  for (size_t r = 0; r < t.rows(); ++r) {
    o << "|";
    for (const auto& c : t.columns()) {
      const std::string& v = t.text(r, c);
      double x = 0;
      o << " " << (decimal_with_point(v) && parse_number(v, x) ? fmt_g(x) : v) << " |";
    }
    o << "\n";
  }
  return o.str();
}

}  // namespace suff
