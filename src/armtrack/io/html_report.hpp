// A standalone HTML page of interactive uPlot charts (uPlot's JS/CSS embedded, so the file opens
// anywhere offline): used by `armtrack report` and `armtrack allan --plot`.
#pragma once

#include <filesystem>
#include <string>
#include <vector>

namespace armtrack::io {

struct ChartSeries {
  std::string label;
  std::vector<double> y;     ///< one value per x; NaN = no point (gap)
  std::string color = "";    ///< CSS colour; "" picks from a palette
  bool points_only = false;  ///< markers without a line (measurements, read-off points)
  bool dashed = false;       ///< fitted lines
};

struct Chart {
  std::string title;
  std::string x_label;
  std::string y_label;
  bool log_x = false;
  bool log_y = false;
  std::vector<double> x;  ///< ascending
  std::vector<ChartSeries> series;
  std::string note;  ///< text under the chart (fitted values, r, …)
};

struct ReportSection {
  std::string heading;
  std::string text;  ///< plain text paragraph(s), escaped on output
  std::vector<Chart> charts;
};

struct Report {
  std::string title;
  std::string subtitle;
  std::vector<ReportSection> sections;
};

/// Where uPlot's dist/ folder is: $ARMTRACK_UPLOT_DIR, else node_modules/uplot/dist of the
/// installed data folder or, for a build-tree executable, of the source tree (core/data_path.hpp).
std::filesystem::path uplot_dir();

/// Renders the page; throws InputError when uPlot's files cannot be read.
std::string render_html(const Report& report);
/// Renders and writes atomically.
void write_html(const std::filesystem::path& path, const Report& report);

}  // namespace armtrack::io
