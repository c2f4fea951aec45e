// OFF reader (Geomview): [ST][C][N]OFF headers, counts on the header line or the next,
// '#' comments anywhere, vertex lines "x y z [nx ny nz] [r g b [a]] [s t]" with integer
// (0-255) or float (0-1) colours, polygon lines "n i1 .. in [colour]". Face colours are
// not used (a warning says so). 4OFF, nOFF and binary OFF are refused with a message.
#include <glm/common.hpp>

#include "mesh/io/readers.h"
#include "prefilter/color.h"
#include "util/text_scan.h"

namespace aplod {

namespace {

bool looksInteger(std::string_view token) {
  return token.find_first_of(".eE") == std::string_view::npos &&
         token.find_first_of("0123456789") != std::string_view::npos;
}

// The file's header, then its vertex and face lines.
class OffParser {
 public:
  OffParser(const std::string& path, std::string_view bytes) : path_(path), bytes_(bytes), lines_(bytes) {}

  Result<RawMesh> parse(const ProgressFn& progress) {
    if (auto ok = header(); !ok) return ok.error();
    if (auto ok = vertices(progress); !ok) return ok.error();
    if (auto ok = faces(progress); !ok) return ok.error();
    if (nextContent(rest_))
      mesh_.warnings.push_back("content after the last face ignored (line " + std::to_string(lines_.lineNumber()) +
                               ")");
    return std::move(mesh_);
  }

 private:
  // The next line with something on it after comments are stripped.
  bool nextContent(std::string_view& content) {
    std::string_view line;
    while (lines_.next(line)) {
      content = trim(stripComment(line));
      if (!content.empty()) return true;
    }
    return false;
  }

  Error lineError(const std::string& what) const {
    return fileError(path_, "line " + std::to_string(lines_.lineNumber()) + ": " + what);
  }

  // [ST][C][N]OFF and the vertex and face counts (on its line or the next).
  Result<void> header() {
    std::string_view token;
    if (!nextContent(rest_) || !nextToken(rest_, token)) return fileError(path_, "empty OFF file");
    std::string_view keyword = token;
    if (keyword.substr(0, 2) == "ST") has_st_ = true, keyword.remove_prefix(2);
    if (keyword.substr(0, 1) == "C") has_color_ = true, keyword.remove_prefix(1);
    if (keyword.substr(0, 1) == "N") has_normal_ = true, keyword.remove_prefix(1);
    if (keyword == "4OFF" || keyword == "nOFF") return fileError(path_, "4OFF/nOFF (non-3D vertices) is not supported");
    if (keyword != "OFF") return fileError(path_, "not an OFF file (header '" + std::string(token) + "')");
    mesh_.format = std::string(token);
    std::string_view peek = rest_, maybe_binary;
    if (nextToken(peek, maybe_binary) && maybe_binary == "BINARY")
      return fileError(path_, "binary OFF is not supported");

    if (trim(rest_).empty() && !nextContent(rest_)) return fileError(path_, "missing vertex and face counts");
    long long counts[2] = {0, 0};
    for (int i = 0; i < 2; ++i) {
      if (!nextToken(rest_, token) || !parseInteger(token, counts[i]) || counts[i] < 0)
        return lineError("expected vertex and face counts");
    }
    nv_ = static_cast<size_t>(counts[0]), nf_ = static_cast<size_t>(counts[1]);
    // Every vertex line takes at least 6 bytes ("0 0 0\n"), every face line 8.
    if (nv_ > bytes_.size() / 6 + 1 || nf_ > bytes_.size() / 8 + 1 || nv_ > kMaxElements)
      return fileError(path_, "declares " + std::to_string(nv_) + " vertices and " + std::to_string(nf_) +
                                  " faces, more than a file of " + std::to_string(bytes_.size()) +
                                  " bytes can hold (truncated?)");
    return {};
  }

  Result<void> vertices(const ProgressFn& progress) {
    mesh_.positions.reserve(nv_);
    size_t colored = 0;
    for (size_t i = 0; i < nv_; ++i) {
      if (!nextContent(rest_))
        return fileError(path_,
                         "declares " + std::to_string(nv_) + " vertices but the file ends after " + std::to_string(i));
      if (auto ok = vertex(i, colored); !ok) return ok;
      if (progress && (i & 0xFFFF) == 0) progress(0.45 * static_cast<double>(i) / nv_);
    }
    if (has_color_ && colored < nv_) {
      if (colored)
        mesh_.warnings.push_back(std::to_string(nv_ - colored) + " of " + std::to_string(nv_) +
                                 " vertices have no colour; colours ignored");
      mesh_.colors.clear();
    }
    return {};
  }

  // "x y z [nx ny nz] [r g b [a]] [s t]"; colours integer (0-255) or float (0-1).
  Result<void> vertex(size_t i, size_t& colored) {
    const size_t fixed = 3 + (has_normal_ ? 3 : 0);
    float values[12];
    size_t count = 0;
    std::string_view tokens[12], token;
    while (count < 12 && nextToken(rest_, token)) {
      if (!parseNumber(token, values[count])) return lineError("bad number '" + std::string(token) + "'");
      tokens[count++] = token;
    }
    if (count < fixed) return lineError("vertex " + std::to_string(i) + " needs " + std::to_string(fixed) + " numbers");
    mesh_.positions.emplace_back(values[0], values[1], values[2]);
    if (has_normal_) mesh_.normals.emplace_back(values[3], values[4], values[5]);
    const size_t st = has_st_ ? 2 : 0;
    const size_t color_count = count - fixed - st;
    if (has_st_) {
      if (count < fixed + st) return lineError("vertex " + std::to_string(i) + " lacks s t");
      mesh_.vertex_uvs.emplace_back(values[count - 2], values[count - 1]);
    }
    if (has_color_) {
      glm::vec3 c(1.0f);
      if (color_count == 3 || color_count == 4) {
        const bool ints =
            looksInteger(tokens[fixed]) && looksInteger(tokens[fixed + 1]) && looksInteger(tokens[fixed + 2]);
        c = glm::vec3(values[fixed], values[fixed + 1], values[fixed + 2]) / (ints ? 255.0f : 1.0f);
        ++colored;
      } else if (color_count != 0) {
        return lineError("vertex " + std::to_string(i) + " has " + std::to_string(color_count) +
                         " colour values (expected 3 or 4)");
      }
      mesh_.colors.push_back(srgbToLinear(glm::clamp(c, 0.0f, 1.0f)));
    }
    return {};
  }

  // "n i1 .. in [colour]"; face colours are counted and ignored.
  Result<void> faces(const ProgressFn& progress) {
    size_t faces_with_color = 0;
    std::vector<uint32_t> polygon;
    std::string_view token;
    for (size_t f = 0; f < nf_; ++f) {
      if (!nextContent(rest_))
        return fileError(path_,
                         "declares " + std::to_string(nf_) + " faces but the file ends after " + std::to_string(f));
      long long n;
      if (!nextToken(rest_, token) || !parseInteger(token, n) || n < 3 || n > 1000000)
        return lineError("face " + std::to_string(f) + " needs a corner count of 3 or more");
      polygon.resize(static_cast<size_t>(n));
      for (long long k = 0; k < n; ++k) {
        long long index;
        if (!nextToken(rest_, token) || !parseInteger(token, index))
          return lineError("face " + std::to_string(f) + " has fewer than " + std::to_string(n) + " indices");
        if (index < 0 || static_cast<size_t>(index) >= nv_)
          return lineError("face " + std::to_string(f) + ": vertex index " + std::to_string(index) +
                           " is out of range (" + std::to_string(nv_) + " vertices)");
        polygon[static_cast<size_t>(k)] = static_cast<uint32_t>(index);
      }
      faces_with_color += !trim(rest_).empty();
      if (mesh_.corners.size() + polygon.size() > kMaxElements) return fileError(path_, "too many face corners");
      mesh_.addPolygon(polygon.data(), polygon.size());
      if (progress && (f & 0xFFFF) == 0) progress(0.45 + 0.45 * static_cast<double>(f) / nf_);
    }
    if (faces_with_color)
      mesh_.warnings.push_back("face colours of " + std::to_string(faces_with_color) + " faces ignored");
    return {};
  }

  const std::string& path_;
  std::string_view bytes_;
  LineReader lines_;
  std::string_view rest_;  // what is left of the current line
  RawMesh mesh_;
  bool has_st_ = false, has_color_ = false, has_normal_ = false;
  size_t nv_ = 0, nf_ = 0;
};

}  // namespace

Result<RawMesh> readOff(const std::string& path, std::string_view bytes, const ProgressFn& progress) {
  auto mesh = OffParser(path, bytes).parse(progress);
  if (mesh) reportProgress(progress, 1.0);
  return mesh;
}

}  // namespace aplod
