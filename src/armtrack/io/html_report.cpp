#include "armtrack/io/html_report.hpp"

#include <cmath>
#include <cstdlib>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "armtrack/core/data_path.hpp"
#include "armtrack/core/error.hpp"
#include "armtrack/core/text_file.hpp"
#include "armtrack/io/atomic_file.hpp"

namespace armtrack::io {
namespace {

std::string read_text(const std::filesystem::path& p) {
  return read_text_file(p, "cannot read uPlot (set ARMTRACK_UPLOT_DIR to its dist/)");
}

std::string escape(const std::string& s) {
  std::string o;
  for (char c : s) {
    switch (c) {
      case '<':
        o += "&lt;";
        break;
      case '>':
        o += "&gt;";
        break;
      case '&':
        o += "&amp;";
        break;
      case '"':
        o += "&quot;";
        break;
      case '\n':
        o += "<br>";
        break;
      default:
        o += c;
    }
  }
  return o;
}

// JSON inside <script>: "</" must not close the element.
std::string script_safe(std::string s) {
  for (std::size_t p = 0; (p = s.find("</", p)) != std::string::npos; p += 3)
    s.replace(p, 2, "<\\/");
  return s;
}

nlohmann::json values(const std::vector<double>& v) {
  nlohmann::json a = nlohmann::json::array();
  for (double d : v) a.push_back(std::isfinite(d) ? nlohmann::json(d) : nlohmann::json(nullptr));
  return a;
}

constexpr const char* kPalette[] = {"#1f77b4", "#d62728", "#2ca02c", "#9467bd",
                                    "#ff7f0e", "#17becf", "#8c564b", "#e377c2"};

constexpr const char* kScript = R"JS(
(function () {
  const charts = JSON.parse(document.getElementById('armtrack-data').textContent);
  window.armtrackCharts = [];
  charts.forEach(function (c, i) {
    const el = document.getElementById('chart-' + i);
    const series = [{label: c.x_label}];
    c.series.forEach(function (s) {
      const o = {label: s.label, stroke: s.color, width: 1.5, spanGaps: !s.points_only};
      if (s.points_only) { o.paths = function () { return null; }; o.points = {show: true, size: 6, fill: s.color}; }
      else { o.points = {show: false}; }
      if (s.dashed) o.dash = [6, 4];
      series.push(o);
    });
    // uPlot prints log-axis ticks with fixed decimals, so 1e-4 came out as "0".
    function logTicks(u, vals) {
      return vals.map(function (v) {
        if (v == null) return '';
        const a = Math.abs(v);
        return a !== 0 && (a < 1e-2 || a >= 1e5) ? v.toExponential(0) : String(+v.toPrecision(3));
      });
    }
    const opts = {
      title: c.title, width: Math.min(1100, window.innerWidth - 40), height: 380, series: series,
      scales: {x: {time: false, distr: c.log_x ? 3 : 1}, y: {distr: c.log_y ? 3 : 1}},
      axes: [{label: c.x_label, values: c.log_x ? logTicks : undefined},
             {label: c.y_label, size: 80, values: c.log_y ? logTicks : undefined}],
    };
    const u = new uPlot(opts, [c.x].concat(c.series.map(function (s) { return s.y; })), el);
    el.setAttribute('data-series', String(c.series.length));
    el.setAttribute('data-rendered', '1');
    window.armtrackCharts.push(u);
  });
  document.body.setAttribute('data-charts', String(charts.length));
})();
)JS";

}  // namespace

std::filesystem::path uplot_dir() {
  if (const char* env = std::getenv("ARMTRACK_UPLOT_DIR"); env && *env) return env;
  return data_path("node_modules/uplot/dist");
}

std::string render_html(const Report& report) {
  const auto dir = uplot_dir();
  const std::string js = read_text(dir / "uPlot.iife.min.js");
  const std::string css = read_text(dir / "uPlot.min.css");
  nlohmann::json data = nlohmann::json::array();
  std::ostringstream body;
  std::size_t index = 0;
  for (const auto& sec : report.sections) {
    body << "<section><h2>" << escape(sec.heading) << "</h2>\n";
    if (!sec.text.empty()) body << "<p>" << escape(sec.text) << "</p>\n";
    for (const auto& c : sec.charts) {
      nlohmann::json cj = {{"title", c.title},
                           {"x_label", c.x_label},
                           {"y_label", c.y_label},
                           {"log_x", c.log_x},
                           {"log_y", c.log_y},
                           {"x", values(c.x)},
                           {"series", nlohmann::json::array()}};
      std::size_t k = 0;
      for (const auto& s : c.series) {
        cj["series"].push_back({{"label", s.label},
                                {"y", values(s.y)},
                                {"color", s.color.empty() ? kPalette[k % 8] : s.color},
                                {"points_only", s.points_only},
                                {"dashed", s.dashed}});
        ++k;
      }
      data.push_back(cj);
      body << "<div class=\"chart\" id=\"chart-" << index++ << "\"></div>\n";
      if (!c.note.empty()) body << "<p class=\"note\">" << escape(c.note) << "</p>\n";
    }
    body << "</section>\n";
  }
  std::ostringstream o;
  o << "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\">\n<title>"
    << escape(report.title) << "</title>\n<style>" << css
    << "\nbody{font-family:sans-serif;margin:20px;color:#222}h1{font-size:1.5em}"
       "h2{font-size:1.2em;border-bottom:1px solid #ccc}.note{font-family:monospace;"
       "white-space:pre-wrap;font-size:.9em;color:#444}.chart{margin:10px 0}</style>\n"
       "</head><body>\n<h1>"
    << escape(report.title) << "</h1>\n<p>" << escape(report.subtitle) << "</p>\n"
    << body.str() << "<script id=\"armtrack-data\" type=\"application/json\">"
    << script_safe(data.dump()) << "</script>\n<script>" << js << "</script>\n<script>" << kScript
    << "</script>\n</body></html>\n";
  return o.str();
}

void write_html(const std::filesystem::path& path, const Report& report) {
  const std::string html = render_html(report);
  AtomicFile f(path);
  f.stream() << html;
  f.commit();
}

}  // namespace armtrack::io
