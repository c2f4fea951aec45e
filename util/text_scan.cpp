#include "util/text_scan.h"

#include <algorithm>
#include <charconv>

namespace aplod {

namespace {
bool isSpace(char c) { return c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v'; }

std::string_view dropPlus(std::string_view token) {
  if (token.size() > 1 && token[0] == '+') token.remove_prefix(1);
  return token;
}

template <class T>
bool parseFull(std::string_view token, T& value) {
  token = dropPlus(token);
  if (token.empty()) return false;
  const auto [end, ec] = std::from_chars(token.data(), token.data() + token.size(), value);
  return ec == std::errc() && end == token.data() + token.size();
}
}  // namespace

bool LineReader::next(std::string_view& line) {
  if (rest_.empty()) return false;
  size_t i = 0;
  while (i < rest_.size() && rest_[i] != '\n' && rest_[i] != '\r') ++i;
  line = rest_.substr(0, i);
  if (i < rest_.size()) {
    if (rest_[i] == '\r' && i + 1 < rest_.size() && rest_[i + 1] == '\n') ++i;
    ++i;
  }
  rest_.remove_prefix(i);
  ++line_;
  return true;
}

bool nextToken(std::string_view& rest, std::string_view& token) {
  size_t i = 0;
  while (i < rest.size() && isSpace(rest[i])) ++i;
  if (i == rest.size()) {
    rest = {};
    return false;
  }
  size_t j = i;
  while (j < rest.size() && !isSpace(rest[j])) ++j;
  token = rest.substr(i, j - i);
  rest.remove_prefix(j);
  return true;
}

std::string_view stripComment(std::string_view line) {
  const size_t hash = line.find('#');
  return hash == std::string_view::npos ? line : line.substr(0, hash);
}

std::string_view trim(std::string_view text) {
  while (!text.empty() && isSpace(text.front())) text.remove_prefix(1);
  while (!text.empty() && isSpace(text.back())) text.remove_suffix(1);
  return text;
}

bool parseNumber(std::string_view token, float& value) { return parseFull(token, value); }
bool parseNumber(std::string_view token, double& value) { return parseFull(token, value); }
bool parseInteger(std::string_view token, long long& value) { return parseFull(token, value); }

TextEncoding detectTextEncoding(std::string_view bytes) {
  TextEncoding e;
  auto starts = [&](std::string_view prefix) { return bytes.substr(0, prefix.size()) == prefix; };
  using namespace std::string_view_literals;
  if (starts("\xEF\xBB\xBF"sv)) {
    e.bom_bytes = 3;
  } else if (starts("\xFF\xFE\x00\x00"sv)) {
    e.unsupported = "UTF-32 little-endian";
  } else if (starts("\x00\x00\xFE\xFF"sv)) {
    e.unsupported = "UTF-32 big-endian";
  } else if (starts("\xFF\xFE"sv)) {
    e.unsupported = "UTF-16 little-endian";
  } else if (starts("\xFE\xFF"sv)) {
    e.unsupported = "UTF-16 big-endian";
  } else {
    // No mark: ASCII text in UTF-16 or UTF-32 puts zero bytes beside every character.
    // Over the first 64 code units of each width, 90% must be an ASCII byte in its place
    // and zeros in the others (a few characters beyond ASCII may break the pattern).
    const auto zeroAt = [&](size_t i) { return bytes[i] == '\0'; };
    const auto asciiAt = [&](size_t i) { return bytes[i] != '\0' && static_cast<unsigned char>(bytes[i]) < 0x80; };
    auto pattern = [&](size_t width, size_t ascii_at) {
      const size_t units = std::min<size_t>(64, bytes.size() / width);
      if (units < 4) return false;
      size_t matching = 0;
      for (size_t u = 0; u < units; ++u) {
        bool match = true;
        for (size_t b = 0; b < width; ++b)
          match = match && (b == ascii_at ? asciiAt(u * width + b) : zeroAt(u * width + b));
        matching += match;
      }
      return 10 * matching >= 9 * units;
    };
    if (pattern(4, 0))
      e.unsupported = "UTF-32 little-endian";
    else if (pattern(4, 3))
      e.unsupported = "UTF-32 big-endian";
    else if (pattern(2, 0))
      e.unsupported = "UTF-16 little-endian";
    else if (pattern(2, 1))
      e.unsupported = "UTF-16 big-endian";
  }
  return e;
}

}  // namespace aplod
