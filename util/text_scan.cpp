#include "util/text_scan.h"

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

}  // namespace aplod
