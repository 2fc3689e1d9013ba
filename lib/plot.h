// PNG plots through gnuplot (analysis layer): each plot names its CSV data, its columns by the names
// of the CSV's header line, title and axis labels with units. Written to a temporary file and
// renamed, like every output.
#pragma once
#include <string>
#include <vector>

namespace suff {

struct PlotSeries {
  std::string csv;         // data file (CSV with a header line)
  std::string x, y;        // column names, resolved against the file's header when plotting
  std::string title;       // legend entry
  std::string style = "linespoints";
};

struct PlotSpec {
  std::string title, xlabel, ylabel;
  bool logx = false, logy = false;
  std::vector<PlotSeries> series;
};

// Throws InputError if a series names a column its CSV does not have, RuntimeFailure if gnuplot is
// missing or fails (nothing is left at `png` then).
void plot_png(const std::string& png, const PlotSpec& spec);

}  // namespace suff
