// Shared helpers for the tests: where the data is, temporary folders, small mesh builders.
#pragma once

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <optional>
#include <random>
#include <string>

#include <gtest/gtest.h>

namespace aplod::test {

namespace fs = std::filesystem;

// The repository's data/ folder (always present).
inline fs::path dataDir() { return fs::path(APLOD_SOURCE_DIR) / "data"; }

// The larger mesh collection outside the repository, if this checkout has it: the
// APLOD_SHARED_DATA environment variable, else ../shared/data next to the repository.
inline std::optional<fs::path> sharedDataDir() {
  if (const char* env = std::getenv("APLOD_SHARED_DATA"); env && *env) {
    if (fs::is_directory(env)) return fs::path(env);
    return std::nullopt;
  }
  const fs::path guess = fs::path(APLOD_SOURCE_DIR).parent_path() / "shared" / "data";
  if (fs::is_directory(guess / "meshes")) return guess;
  return std::nullopt;
}

#define APLOD_REQUIRE_SHARED_DATA(dir)                                                                 \
  const auto dir##_opt = ::aplod::test::sharedDataDir();                                               \
  if (!dir##_opt) GTEST_SKIP() << "../shared/data is not present (set APLOD_SHARED_DATA to run this)"; \
  const std::filesystem::path dir = *dir##_opt

// A fresh folder removed when the test ends.
class TempDir {
 public:
  TempDir() {
    std::random_device rd;
    path_ = fs::temp_directory_path() / ("aplod-test-" + std::to_string(rd()) + std::to_string(rd()));
    fs::create_directories(path_);
  }
  ~TempDir() {
    std::error_code ec;
    fs::remove_all(path_, ec);
  }
  TempDir(const TempDir&) = delete;
  TempDir& operator=(const TempDir&) = delete;

  const fs::path& path() const { return path_; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  // Writes `contents` to a file in the folder and returns its path.
  std::string write(const std::string& name, const std::string& contents) const {
    std::ofstream out(path_ / name, std::ios::binary);
    out << contents;
    return file(name);
  }

 private:
  fs::path path_;
};

inline std::string readAll(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

}  // namespace aplod::test
