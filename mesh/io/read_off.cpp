// OFF reader (Geomview): [ST][C][N]OFF headers, counts on the header line or the next,
// '#' comments anywhere, vertex lines "x y z [nx ny nz] [r g b [a]] [s t]" with integer
// (0-255) or float (0-1) colours, polygon lines "n i1 .. in [colour]". Face colours are
// not used (a warning says so). 4OFF, nOFF and binary OFF are refused with a message.
#include <glm/common.hpp>

#include "mesh/io/readers.h"
#include "util/text_scan.h"
#include "prefilter/color.h"

namespace aplod {

namespace {

std::string lineError(size_t line, const std::string& what) { return "line " + std::to_string(line) + ": " + what; }

bool looksInteger(std::string_view token) {
  return token.find_first_of(".eE") == std::string_view::npos && token.find_first_of("0123456789") != std::string_view::npos;
}

}  // namespace

Result<RawMesh> readOff(const std::string& path, std::string_view bytes, const ProgressFn& progress) {
  RawMesh mesh;
  LineReader lines(bytes);
  std::string_view line, rest, token;
  // The next line with something on it after comments are stripped.
  auto nextContent = [&](std::string_view& content) {
    while (lines.next(line)) {
      content = trim(stripComment(line));
      if (!content.empty()) return true;
    }
    return false;
  };

  if (!nextContent(rest) || !nextToken(rest, token)) return fileError(path, "empty OFF file");
  std::string_view keyword = token;
  bool has_st = false, has_color = false, has_normal = false;
  if (keyword.substr(0, 2) == "ST") has_st = true, keyword.remove_prefix(2);
  if (keyword.substr(0, 1) == "C") has_color = true, keyword.remove_prefix(1);
  if (keyword.substr(0, 1) == "N") has_normal = true, keyword.remove_prefix(1);
  if (keyword == "4OFF" || keyword == "nOFF") return fileError(path, "4OFF/nOFF (non-3D vertices) is not supported");
  if (keyword != "OFF") return fileError(path, "not an OFF file (header '" + std::string(token) + "')");
  mesh.format = std::string(token);
  std::string_view peek = rest, maybe_binary;
  if (nextToken(peek, maybe_binary) && maybe_binary == "BINARY") return fileError(path, "binary OFF is not supported");

  if (trim(rest).empty() && !nextContent(rest)) return fileError(path, "missing vertex and face counts");
  long long counts[3] = {0, 0, 0};
  for (int i = 0; i < 2; ++i) {
    if (!nextToken(rest, token) || !parseInteger(token, counts[i]) || counts[i] < 0)
      return fileError(path, lineError(lines.lineNumber(), "expected vertex and face counts"));
  }
  const size_t nv = static_cast<size_t>(counts[0]), nf = static_cast<size_t>(counts[1]);
  // Every vertex line takes at least 6 bytes ("0 0 0\n"), every face line 8.
  if (nv > bytes.size() / 6 + 1 || nf > bytes.size() / 8 + 1 || nv > kMaxElements)
    return fileError(path, "declares " + std::to_string(nv) + " vertices and " + std::to_string(nf) +
                               " faces, more than a file of " + std::to_string(bytes.size()) + " bytes can hold (truncated?)");

  const size_t fixed = 3 + (has_normal ? 3 : 0);
  mesh.positions.reserve(nv);
  size_t colored = 0;
  for (size_t i = 0; i < nv; ++i) {
    if (!nextContent(rest))
      return fileError(path, "declares " + std::to_string(nv) + " vertices but the file ends after " + std::to_string(i));
    float values[12];
    size_t count = 0;
    std::string_view tokens[12];
    while (count < 12 && nextToken(rest, token)) {
      if (!parseNumber(token, values[count]))
        return fileError(path, lineError(lines.lineNumber(), "bad number '" + std::string(token) + "'"));
      tokens[count++] = token;
    }
    if (count < fixed)
      return fileError(path, lineError(lines.lineNumber(), "vertex " + std::to_string(i) + " needs " + std::to_string(fixed) + " numbers"));
    mesh.positions.emplace_back(values[0], values[1], values[2]);
    if (has_normal) mesh.normals.emplace_back(values[3], values[4], values[5]);
    const size_t st = has_st ? 2 : 0;
    const size_t color_count = count - fixed - st;
    if (has_st) {
      if (count < fixed + st) return fileError(path, lineError(lines.lineNumber(), "vertex " + std::to_string(i) + " lacks s t"));
      mesh.vertex_uvs.emplace_back(values[count - 2], values[count - 1]);
    }
    if (has_color) {
      glm::vec3 c(1.0f);
      if (color_count == 3 || color_count == 4) {
        const bool ints = looksInteger(tokens[fixed]) && looksInteger(tokens[fixed + 1]) && looksInteger(tokens[fixed + 2]);
        c = glm::vec3(values[fixed], values[fixed + 1], values[fixed + 2]) / (ints ? 255.0f : 1.0f);
        ++colored;
      } else if (color_count != 0) {
        return fileError(path, lineError(lines.lineNumber(), "vertex " + std::to_string(i) + " has " + std::to_string(color_count) +
                                                                 " colour values (expected 3 or 4)"));
      }
      mesh.colors.push_back(srgbToLinear(glm::clamp(c, 0.0f, 1.0f)));
    }
    if (progress && (i & 0xFFFF) == 0) progress(0.45 * static_cast<double>(i) / nv);
  }
  if (has_color && colored < nv) {
    if (colored) mesh.warnings.push_back(std::to_string(nv - colored) + " of " + std::to_string(nv) + " vertices have no colour; colours ignored");
    mesh.colors.clear();
  }

  size_t faces_with_color = 0;
  std::vector<uint32_t> polygon;
  for (size_t f = 0; f < nf; ++f) {
    if (!nextContent(rest))
      return fileError(path, "declares " + std::to_string(nf) + " faces but the file ends after " + std::to_string(f));
    long long n;
    if (!nextToken(rest, token) || !parseInteger(token, n) || n < 3 || n > 1000000)
      return fileError(path, lineError(lines.lineNumber(), "face " + std::to_string(f) + " needs a corner count of 3 or more"));
    polygon.resize(static_cast<size_t>(n));
    for (long long k = 0; k < n; ++k) {
      long long index;
      if (!nextToken(rest, token) || !parseInteger(token, index))
        return fileError(path, lineError(lines.lineNumber(), "face " + std::to_string(f) + " has fewer than " + std::to_string(n) + " indices"));
      if (index < 0 || static_cast<size_t>(index) >= nv)
        return fileError(path, lineError(lines.lineNumber(), "face " + std::to_string(f) + ": vertex index " + std::to_string(index) +
                                                                 " is out of range (" + std::to_string(nv) + " vertices)"));
      polygon[static_cast<size_t>(k)] = static_cast<uint32_t>(index);
    }
    faces_with_color += !trim(rest).empty();
    if (mesh.corners.size() + polygon.size() > kMaxElements) return fileError(path, "too many face corners");
    mesh.addPolygon(polygon.data(), polygon.size());
    if (progress && (f & 0xFFFF) == 0) progress(0.45 + 0.45 * static_cast<double>(f) / nf);
  }
  if (faces_with_color) mesh.warnings.push_back("face colours of " + std::to_string(faces_with_color) + " faces ignored");
  if (nextContent(rest)) mesh.warnings.push_back("content after the last face ignored (line " + std::to_string(lines.lineNumber()) + ")");
  reportProgress(progress, 1.0);
  return mesh;
}

}  // namespace aplod
