#include "util/format.h"

#include <cmath>
#include <cstdio>
#include <sstream>

namespace aplod {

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

std::string floatText(double v) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.9g", std::isfinite(v) ? v : 0.0);
  return buffer;
}

std::string secondsText(double seconds) { return seconds < 10 ? fixed(seconds, 2) + " s" : fixed(seconds, 1) + " s"; }

double secondsSince(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace aplod
