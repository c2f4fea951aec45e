// Output helpers: the progress line and number formatting.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include "cli/cli.h"

namespace aplod::cli {

ProgressLine::ProgressLine(std::string label)
    : label_(std::move(label)),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_),
      terminal_(::isatty(STDERR_FILENO) == 1) {}

ProgressLine::~ProgressLine() { done(); }

void ProgressLine::update(double fraction) {
  if (!terminal_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - start_ < std::chrono::seconds(1) || now - last_draw_ < std::chrono::milliseconds(100)) return;
  last_draw_ = now;
  drawn_ = true;
  const int percent = static_cast<int>(std::lround(100.0 * std::clamp(fraction, 0.0, 1.0)));
  std::fprintf(stderr, "\r\033[K%s %3d%% (%s)", label_.c_str(), percent, secondsText(secondsSince(start_)).c_str());
  std::fflush(stderr);
}

void ProgressLine::done() {
  if (!drawn_) return;
  std::fprintf(stderr, "\r\033[K");
  std::fflush(stderr);
  drawn_ = false;
}

std::string flagName(std::string_view name) { return std::string("--").append(name); }

std::string vec3Text(glm::vec3 v, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

}  // namespace aplod::cli
