#include "armtrack/app/progress.hpp"

#include <unistd.h>

#include <algorithm>
#include <cstdio>

namespace armtrack::app {

ProgressLine::ProgressLine(std::string prefix, bool bar)
    : prefix_(std::move(prefix)), bar_(bar), tty_(isatty(fileno(stderr)) == 1) {}

void ProgressLine::percent(int pct) {
  pct = std::clamp(pct, 0, 100);
  if (pct == 100 && last_tenth_ == 10) return;  // the line is finished (commands end on 100 too)
  char text[96];
  if (bar_) {
    constexpr int kWidth = 40;
    const int fill = kWidth * pct / 100;
    std::snprintf(text, sizeof text, "%s [%.*s%*s] %3d%%", prefix_.c_str(), fill,
                  "########################################", kWidth - fill, "", pct);
  } else {
    std::snprintf(text, sizeof text, "%s: %3d%%", prefix_.c_str(), pct);
  }
  if (tty_) {
    std::fprintf(stderr, "\r%s%s", text, pct == 100 ? "\n" : "");
    drawn_ = pct == 100 ? 0 : std::char_traits<char>::length(text);
  } else if (pct / 10 != last_tenth_) {
    std::fprintf(stderr, "%s\n", text);
  }
  last_tenth_ = pct / 10;
}

void ProgressLine::fraction(std::size_t done, std::size_t total) {
  percent(total == 0 ? 100 : static_cast<int>(100 * std::min(done, total) / total));
}

void ProgressLine::status(const std::string& text) {
  const std::string line = prefix_.empty() ? text : prefix_ + ": " + text;
  if (tty_) {
    std::fprintf(stderr, "\r%-*s", static_cast<int>(std::max(drawn_, line.size())), line.c_str());
    drawn_ = line.size();
  } else if (line != last_status_) {
    std::fprintf(stderr, "%s\n", line.c_str());
  }
  last_status_ = line;
}

void ProgressLine::clear() {
  if (tty_ && drawn_ > 0) std::fprintf(stderr, "\r%*s\r", static_cast<int>(drawn_), "");
  drawn_ = 0;
}

}  // namespace armtrack::app
