// PNG plots through gnuplot (analysis layer): each plot names its CSV data, its columns, title and
// axis labels with units. Written to a temporary file and renamed, like every output.
#pragma once
#include <string>
#include <vector>

namespace suff {

struct PlotSeries {
  std::string csv;         // data file (CSV with a header line)
  int x_column = 1, y_column = 2;  // 1-based
  std::string title;       // legend entry
  std::string style = "linespoints";
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::vector<PlotSeries> series;
};

// Throws RuntimeFailure if gnuplot is missing or fails (nothing is left at `png` then).
void plot_png(const std::string& png, const PlotSpec& spec);

}  // namespace suff
