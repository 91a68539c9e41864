// Progress of a long command on stderr: on a terminal one line redrawn in place ("\r"); on a
// pipe or a log file (no terminal) a line at every tenth of the way and at every new status, so
// the log reads line by line instead of as one line of carriage returns.
#pragma once

#include <cstddef>
#include <string>

namespace armtrack::app {

class ProgressLine {
 public:
  /// `prefix` starts every line ("arm", "train"); `bar`: draw a 40-column bar before the percent.
  explicit ProgressLine(std::string prefix, bool bar = false);
  /// Percent done, 0–100; 100 ends the line (a second 100 prints nothing).
  void percent(int pct);
  void fraction(std::size_t done, std::size_t total);
  /// A status text in place of a percent (what is being done now).
  void status(const std::string& text);
  /// Clears a redrawn line (terminal) so the command's own output starts on a clean line.
  void clear();

 private:
  std::string prefix_;
  bool bar_;
  bool tty_;
  int last_tenth_ = -1;
  std::size_t drawn_ = 0;  // characters of the line last drawn in place
  std::string last_status_;
};

}  // namespace armtrack::app
