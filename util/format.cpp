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

std::string validUtf8(const std::string& text) {
  std::string out;
  out.reserve(text.size());
  const auto* p = reinterpret_cast<const unsigned char*>(text.data());
  const size_t n = text.size();
  for (size_t i = 0; i < n;) {
    const unsigned char c = p[i];
    // The sequence's length and the range of its second byte (RFC 3629: no overlong forms,
    // no surrogates, nothing above U+10FFFF).
    size_t len = 0;
    unsigned char lo = 0x80, hi = 0xBF;
    if (c < 0x80)
      len = 1;
    else if (c >= 0xC2 && c <= 0xDF)
      len = 2;
    else if (c == 0xE0)
      len = 3, lo = 0xA0;
    else if (c == 0xED)
      len = 3, hi = 0x9F;
    else if (c >= 0xE1 && c <= 0xEF)
      len = 3;
    else if (c == 0xF0)
      len = 4, lo = 0x90;
    else if (c >= 0xF1 && c <= 0xF3)
      len = 4;
    else if (c == 0xF4)
      len = 4, hi = 0x8F;
    bool valid = len > 0 && i + len <= n;
    for (size_t k = 1; valid && k < len; ++k)
      valid = k == 1 ? p[i + 1] >= lo && p[i + 1] <= hi : p[i + k] >= 0x80 && p[i + k] <= 0xBF;
    if (valid) {
      out.append(text, i, len);
      i += len;
    } else {
      static const char* digits = "0123456789ABCDEF";
      out += "\\x";
      out += digits[c >> 4];
      out += digits[c & 15];
      ++i;
    }
  }
  return out;
}

}  // namespace aplod
