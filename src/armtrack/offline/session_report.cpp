#include "armtrack/offline/session_report.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>
#include <numbers>

#include "armtrack/train/exercise.hpp"

namespace armtrack::offline {

namespace {

std::string esc(std::string_view s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '&': out += "&amp;"; break;
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '"': out += "&quot;"; break;
      case '\'': out += "&#39;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string num(double v, int digits = 3) {
  if (!std::isfinite(v)) return "–";
  char buf[48];
  std::snprintf(buf, sizeof buf, "%.*g", digits, v);
  return buf;
}

/// A line plot as inline SVG: `x`, `y` (NaN = gap); points drawn as dots when `dots`.
std::string svg_plot(const std::string& title, const std::string& x_label,
                     const std::vector<double>& x, const std::vector<double>& y, bool dots) {
  constexpr double W = 330, H = 150, L = 44, R = 8, T = 18, B = 28;
  double x0 = INFINITY, x1 = -INFINITY, y0 = INFINITY, y1 = -INFINITY;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(y[i])) continue;
    x0 = std::min(x0, x[i]);
    x1 = std::max(x1, x[i]);
    y0 = std::min(y0, y[i]);
    y1 = std::max(y1, y[i]);
  }
  std::string s = "<figure><svg viewBox=\"0 0 330 150\" width=\"330\" height=\"150\" role=\"img\">"
                  "<title>" + esc(title) + "</title>"
                  "<text x=\"" + num(L, 4) + "\" y=\"12\" class=\"t\">" + esc(title) + "</text>";
  s += "<rect x=\"44\" y=\"18\" width=\"278\" height=\"104\" class=\"frame\"/>";
  if (!(x1 >= x0)) return s + "<text x=\"120\" y=\"75\">no values</text></svg></figure>";
  if (x1 == x0) x1 = x0 + 1;
  if (y1 == y0) { y0 -= 0.5; y1 += 0.5; }
  const auto px = [&](double v) { return L + (v - x0) / (x1 - x0) * (W - L - R); };
  const auto py = [&](double v) { return H - B - (v - y0) / (y1 - y0) * (H - T - B); };
  s += "<text x=\"40\" y=\"22\" class=\"a\" text-anchor=\"end\">" + num(y1) + "</text>";
  s += "<text x=\"40\" y=\"122\" class=\"a\" text-anchor=\"end\">" + num(y0) + "</text>";
  s += "<text x=\"44\" y=\"136\" class=\"a\">" + num(x0) + "</text>";
  s += "<text x=\"322\" y=\"136\" class=\"a\" text-anchor=\"end\">" + num(x1) + "</text>";
  s += "<text x=\"183\" y=\"147\" class=\"a\" text-anchor=\"middle\">" + esc(x_label) + "</text>";
  std::string path;
  bool pen = false;
  for (std::size_t i = 0; i < x.size(); ++i) {
    if (!std::isfinite(y[i])) { pen = false; continue; }
    path += (pen ? " L" : " M") + num(px(x[i]), 6) + " " + num(py(y[i]), 6);
    pen = true;
    if (dots)
      s += "<circle cx=\"" + num(px(x[i]), 6) + "\" cy=\"" + num(py(y[i]), 6) + "\" r=\"2.5\"/>";
  }
  s += "<path d=\"" + path + "\" class=\"l\"/></svg></figure>";
  return s;
}

const char* kStyle = R"(
body { font: 11pt/1.35 system-ui, sans-serif; color: #111; margin: 1.5cm; }
h1 { font-size: 17pt; margin: 0 0 4px; } h2 { font-size: 12pt; margin: 14px 0 6px; }
.meta { color: #444; } table { border-collapse: collapse; font-size: 9pt; }
th, td { border: 1px solid #bbb; padding: 2px 5px; text-align: right; } th { background: #eee; }
td:first-child, th:first-child { text-align: left; }
figure { display: inline-block; margin: 4px; } svg { font-size: 9px; }
svg .frame { fill: none; stroke: #999; } svg .l { fill: none; stroke: #1f5fa8; stroke-width: 1.3; }
svg circle { fill: #1f5fa8; } svg .t { font-weight: 600; font-size: 10px; } svg .a { fill: #444; }
pre { white-space: pre-wrap; font-size: 8.5pt; background: #f6f6f6; padding: 4px; }
.note { border-left: 3px solid #1f5fa8; padding-left: 6px; margin: 4px 0; }
@page { size: A4; margin: 1.2cm; }
@media print { body { margin: 0; } h2 { break-after: avoid; } figure, tr { break-inside: avoid; } }
)";

}  // namespace

std::string session_report_html(const SessionReportInput& in) {
  const auto& s = in.session;
  const auto& metrics = train::metric_columns();
  std::string h = "<!doctype html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>armtrack session " +
                  std::to_string(s.id) + " — " + esc(s.patient) + "</title><style>" + kStyle +
                  "</style></head><body>\n";
  h += "<h1>Session " + std::to_string(s.id) + " · patient " + esc(s.patient) + "</h1>\n";
  h += "<p class=\"meta\">" + esc(s.started_at) + (s.ended_at.empty() ? "" : " – " + esc(s.ended_at)) +
       " · " + esc(s.source) + ", " + esc(s.status) + " · workspace " + esc(s.workspace_mode) +
       " · " + std::to_string(in.trials.size()) + " trials, " + std::to_string(s.successes) +
       " successes · raw log SHA-256 " + esc(s.raw_log_sha256.empty() ? "not recorded" : s.raw_log_sha256.substr(0, 16) + "…") +
       "</p>\n";

  // Per exercise: trials, successes, levels and the mean of every metric that applies.
  struct Acc {
    int trials = 0, successes = 0, min_level = 1 << 30, max_level = -(1 << 30);
    std::vector<double> sum, n;
  };
  std::map<int, Acc> per;
  for (const auto& t : in.trials) {
    Acc& a = per[static_cast<int>(t.exercise)];
    a.sum.resize(metrics.size());
    a.n.resize(metrics.size());
    ++a.trials;
    a.successes += t.success ? 1 : 0;
    a.min_level = std::min(a.min_level, t.level);
    a.max_level = std::max(a.max_level, t.level);
    for (std::size_t m = 0; m < metrics.size(); ++m) {
      const double v = t.*(metrics[m].member);
      if (std::isfinite(v)) { a.sum[m] += v; a.n[m] += 1; }
    }
  }
  std::vector<bool> used(metrics.size(), false);
  for (const auto& [k, a] : per)
    for (std::size_t m = 0; m < metrics.size(); ++m) used[m] = used[m] || a.n[m] > 0;
  // One column per exercise (at most five), one row per count and metric: fits a portrait page.
  h += "<h2>Exercises</h2>\n<table><tr><th></th>";
  for (const auto& [k, a] : per)
    h += "<th>" + esc(train::exercise_name(static_cast<train::ExerciseKind>(k))) + "</th>";
  h += "</tr>\n";
  const auto row = [&](const std::string& name, const auto& cell) {
    h += "<tr><td>" + esc(name) + "</td>";
    for (const auto& [k, a] : per) h += "<td>" + cell(a) + "</td>";
    h += "</tr>\n";
  };
  row("trials", [](const Acc& a) { return std::to_string(a.trials); });
  row("successes", [](const Acc& a) { return std::to_string(a.successes); });
  row("levels", [](const Acc& a) {
    return std::to_string(a.min_level) +
           (a.max_level != a.min_level ? "–" + std::to_string(a.max_level) : "");
  });
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    if (!used[m]) continue;
    row(std::string(metrics[m].name) + " (mean)", [&](const Acc& a) {
      return a.n[m] > 0 ? num(a.sum[m] / a.n[m], 4) : std::string("–");
    });
  }
  if (per.empty()) h += "<tr><td>no trials</td></tr>\n";
  h += "</table>\n";

  // Each metric over the trials, and the elbow flexion over the session.
  h += "<h2>Trials</h2>\n";
  std::vector<double> trial_no;
  for (const auto& t : in.trials) trial_no.push_back(t.trial);
  for (std::size_t m = 0; m < metrics.size(); ++m) {
    if (!used[m]) continue;
    std::vector<double> y;
    for (const auto& t : in.trials) y.push_back(t.*(metrics[m].member));
    h += svg_plot(std::string(metrics[m].name), "trial", trial_no, y, true);
  }
  h += "\n<h2>Elbow flexion</h2>\n";
  if (in.replay && !in.replay->frames.empty()) {
    const auto& f = in.replay->frames;
    const std::size_t step = std::max<std::size_t>(1, f.size() / 600);
    std::vector<double> x, y;
    for (std::size_t i = 0; i < f.size(); i += step) {
      x.push_back(f[i].pose.t - in.replay->t0());
      y.push_back(f[i].pose.joints.elbow_flexion * 180.0 / std::numbers::pi);
    }
    h += svg_plot("elbow flexion (deg)", "time (s)", x, y, false);
  } else {
    h += "<p>Not plotted: " + esc(in.replay_error) + "</p>";
  }
  h += "\n<h2>Plan</h2>\n<pre>" + esc(s.plan_json) + "</pre>\n<h2>Therapist notes</h2>\n";
  int shown = 0;
  for (const auto& n : in.notes) {
    if (n.session && *n.session != s.id) continue;
    ++shown;
    h += "<div class=\"note\"><b>" + esc(n.author.empty() ? "—" : n.author) + "</b>, " +
         esc(n.created_at) + (n.session ? "" : " (on the patient)") + ": " + esc(n.text) + "</div>\n";
  }
  if (!shown) h += "<p>No notes.</p>\n";
  if (!s.notes.empty()) h += "<div class=\"note\">" + esc(s.notes) + "</div>\n";
  h += "</body></html>\n";
  return h;
}

}  // namespace armtrack::offline
