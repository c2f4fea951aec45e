// Locale-independent scanning of text mesh formats (OBJ, MTL, OFF, ASCII PLY and STL).
#pragma once

#include <cstddef>
#include <string_view>

namespace aplod {

// What a text file's first bytes say of its encoding. A UTF-8 byte-order mark is skipped
// (returned as `bom_bytes`); UTF-16 and UTF-32, with a byte-order mark or recognized by the
// zero bytes between ASCII characters, are named in `unsupported` ("UTF-16
// little-endian", ...): the readers take ASCII and UTF-8 only.
struct TextEncoding {
  size_t bom_bytes = 0;
  std::string_view unsupported;  // empty: ASCII or UTF-8
};
TextEncoding detectTextEncoding(std::string_view bytes);

// Splits a buffer into lines ('\n', '\r\n' or '\r'), counting from line 1.
class LineReader {
 public:
  explicit LineReader(std::string_view text) : rest_(text) {}
  bool next(std::string_view& line);
  size_t lineNumber() const { return line_; }
  // What has not been read yet.
  std::string_view rest() const { return rest_; }

 private:
  std::string_view rest_;
  size_t line_ = 0;
};

// Pops the next run of non-whitespace characters; false when only whitespace is left.
bool nextToken(std::string_view& rest, std::string_view& token);
// The line up to its first '#', which starts a comment in OBJ, MTL and OFF.
std::string_view stripComment(std::string_view line);
std::string_view trim(std::string_view text);

// The whole token must be a number; "nan" and "inf" parse (callers reject them with a
// message that says so), a leading '+' is accepted.
bool parseNumber(std::string_view token, float& value);
bool parseNumber(std::string_view token, double& value);
bool parseInteger(std::string_view token, long long& value);

}  // namespace aplod
