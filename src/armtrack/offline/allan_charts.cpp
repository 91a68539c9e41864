#include "armtrack/offline/allan_charts.hpp"

#include <cmath>
#include <cstdio>
#include <optional>

namespace armtrack::offline {

std::string params_note(const noise::AxisResult& r) {
  const auto& p = r.params;
  char buf[512];
  auto region = [](const std::optional<noise::SlopeRegion>& g) {
    if (!g) return std::string("no region found");
    char b[96];
    std::snprintf(b, sizeof b, "fitted %.3g–%.3g s", g->tau_lo, g->tau_hi);
    return std::string(b);
  };
  std::snprintf(buf, sizeof buf,
                "%s: random walk N = %.4g %s/√Hz (%s); bias instability B = %.4g %s (min at "
                "%.3g s); rate random walk K = %.4g (%s); quantisation Q = %.4g (%s)",
                r.name.c_str(), p.N(), r.unit.c_str(), region(p.random_walk).c_str(),
                p.bias_instability, r.unit.c_str(), p.bias_instability_tau, p.K(),
                region(p.rate_random_walk).c_str(), p.Q(), region(p.quantization).c_str());
  return buf;
}

io::Chart allan_chart(const noise::AxisResult& r) {
  io::Chart c;
  c.title = r.name + " Allan deviation";
  c.x_label = "τ (s)";
  c.y_label = "σ(τ) " + r.unit;
  c.log_x = c.log_y = true;
  io::ChartSeries dev{"σ(τ)", {}, "#1f77b4"}, lo{"68.3 % low", {}, "#9ecae1"},
      hi{"68.3 % high", {}, "#9ecae1"};
  for (const auto& p : r.curve) {
    c.x.push_back(p.tau);
    dev.y.push_back(p.dev);
    lo.y.push_back(p.dev_lo);
    hi.y.push_back(p.dev_hi);
  }
  c.series = {dev, lo, hi};
  auto line = [&](const std::optional<noise::SlopeRegion>& g, const std::string& label,
                  const char* color) {
    if (!g) return;
    io::ChartSeries s{label, {}, color, false, true};
    for (double t : c.x) s.y.push_back(t >= g->tau_lo / 3 && t <= g->tau_hi * 3 ? g->at(t) : NAN);
    c.series.push_back(s);
  };
  line(r.params.random_walk, "slope −½ fit", "#d62728");
  line(r.params.rate_random_walk, "slope +½ fit", "#2ca02c");
  line(r.params.quantization, "slope −1 fit", "#9467bd");
  io::ChartSeries marks{"read-off points", std::vector<double>(c.x.size(), NAN), "#000000", true};
  auto mark = [&](double tau, double value) {
    if (!(value > 0) || c.x.empty()) return;
    std::size_t best = 0;
    for (std::size_t i = 1; i < c.x.size(); ++i)
      if (std::abs(std::log(c.x[i] / tau)) < std::abs(std::log(c.x[best] / tau))) best = i;
    marks.y[best] = value;
  };
  if (r.params.random_walk) mark(1.0, r.params.random_walk->at(1.0));
  if (r.params.rate_random_walk) mark(3.0, r.params.rate_random_walk->at(3.0));
  if (r.params.bias_instability > 0)
    mark(r.params.bias_instability_tau, r.params.bias_instability * 0.664);
  c.series.push_back(marks);
  c.note = params_note(r);
  return c;
}

}  // namespace armtrack::offline
