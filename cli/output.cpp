// Output helpers: the progress line and number formatting.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <sstream>

#include <unistd.h>

#include "cli/cli.h"

namespace aplod::cli {

ProgressLine::ProgressLine(std::string label)
    : label_(std::move(label)), start_(std::chrono::steady_clock::now()), last_draw_(start_), terminal_(::isatty(STDERR_FILENO) == 1) {}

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

std::string withCommas(unsigned long long n) {
  std::string digits = std::to_string(n), out;
  for (size_t i = 0; i < digits.size(); ++i) {
    if (i > 0 && (digits.size() - i) % 3 == 0) out += ',';
    out += digits[i];
  }
  return out;
}

std::string fixed(double value, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << value;
  return s.str();
}

std::string numberText(double value) {
  std::string s = std::to_string(value);
  s.erase(s.find_last_not_of('0') + 1);
  if (!s.empty() && s.back() == '.') s.pop_back();
  return s;
}

std::string bytesText(unsigned long long bytes) {
  if (bytes < 1024) return std::to_string(bytes) + " B";
  if (bytes < 1024ull * 1024) return fixed(bytes / 1024.0, 1) + " KiB";
  if (bytes < 1024ull * 1024 * 1024) return fixed(bytes / (1024.0 * 1024), 1) + " MiB";
  return fixed(bytes / (1024.0 * 1024 * 1024), 2) + " GiB";
}

std::string secondsText(double seconds) { return seconds < 10 ? fixed(seconds, 2) + " s" : fixed(seconds, 1) + " s"; }

std::string vec3Text(glm::vec3 v, int digits) {
  std::ostringstream s;
  s.precision(digits);
  s << "(" << v.x << ", " << v.y << ", " << v.z << ")";
  return s.str();
}

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace aplod::cli
