// Markdown helpers of the report module (analysis layer).
#pragma once
#include <string>

#include "csv_table.h"

namespace suff {

// A CSV table as a markdown table; cells that are decimal numbers with a point or an exponent are
// printed to 4 significant digits, the others as they are.
std::string md_table(const CsvTable& t);
std::string fmt_g(double v, int digits = 4);   // printf %.<digits>g
std::string pct(double ratio);                 // 100 ratio, %.3g, then " %"

}  // namespace suff
