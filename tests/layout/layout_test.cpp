// The layout (README, Layout): the folders in data-flow order, each using only the folders
// before it. Every #include of every source file, and every library each module's CMake
// target links (the link graph CMake wrote at configure time), keep to that order; the
// libraries aplod builds on stay in the folders that own them (no Embree in the viewer, no
// CGAL outside the LOD chain and the atlas). And every C++ file is formatted as
// .clang-format says.
#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <unistd.h>

#include "tests/test_support.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;

// The modules in data-flow order: each may use those before it, never those after.
const std::vector<std::string> kOrder = {"util", "prefilter", "mesh",   "gen",    "lod",      "atlas", "asset",
                                         "bake", "gltf",      "verify", "viewer", "pipeline", "bench", "cli"};

int rank(const std::string& folder) {
  const auto it = std::find(kOrder.begin(), kOrder.end(), folder);
  return it == kOrder.end() ? -1 : static_cast<int>(it - kOrder.begin());
}

// The modules each module may use directly (the README's Layout table), and through them
// what those use; the last three use everything before them.
const std::map<std::string, std::vector<std::string>> kUses = {{"util", {}},
                                                               {"prefilter", {}},
                                                               {"mesh", {"util", "prefilter"}},
                                                               {"gen", {"mesh"}},
                                                               {"lod", {"mesh"}},
                                                               {"atlas", {"mesh"}},
                                                               {"asset", {"mesh", "lod", "atlas"}},
                                                               {"bake", {"asset", "prefilter"}},
                                                               {"gltf", {"asset", "prefilter"}},
                                                               {"verify", {"bake", "asset", "gltf"}},
                                                               {"viewer", {"asset", "mesh"}}};

std::set<std::string> mayUse(const std::string& module) {
  std::set<std::string> out;
  const auto it = kUses.find(module);
  if (it == kUses.end()) {  // pipeline, bench, cli: everything before them
    for (int i = 0; i < rank(module); ++i) out.insert(kOrder[static_cast<size_t>(i)]);
    return out;
  }
  for (const std::string& used : it->second) {
    out.insert(used);
    for (const std::string& deeper : mayUse(used)) out.insert(deeper);
  }
  return out;
}

// The libraries outside aplod each module may link (and whose headers it may include),
// after the README's Layout table.
struct External {
  std::string name;    // as CMake names it
  std::string header;  // the start of its include paths, "" for none worth checking
  std::set<std::string> modules;
};
const std::vector<External>& externals() {
  static const std::vector<External> list = {
      {"embree", "embree3/", {"bake", "verify", "pipeline", "bench", "cli"}},
      {"CGAL::CGAL", "CGAL/", {"lod", "atlas"}},
      {"OpenMeshCore", "OpenMesh/", {"lod", "bench"}},
      {"OpenMeshTools", "OpenMesh/", {"lod", "bench"}},
      {"OpenImageIO::OpenImageIO", "OpenImageIO/", {"util", "mesh", "asset", "bench"}},
      {"OpenSSL::Crypto", "openssl/", {"util"}},
      {"meshoptimizer::meshoptimizer", "meshoptimizer.h", {"bench"}},
      {"PkgConfig::STB", "stb_rect_pack.h", {"atlas"}},
      {"GLEW::GLEW", "GL/", {"viewer"}},
      {"OpenGL::OpenGL", "GL/", {"viewer"}},
      {"OpenGL::EGL", "EGL/", {"viewer"}},
      {"glfw", "GLFW/", {"viewer"}},
      {"PkgConfig::IMGUI", "imgui", {"viewer"}},
  };
  return list;
}

fs::path sourceDir() { return fs::path(APLOD_SOURCE_DIR); }

// Every .h and .cpp under a folder of the repository.
std::vector<fs::path> sources(const fs::path& folder) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::recursive_directory_iterator(folder))
    if (entry.is_regular_file() && (entry.path().extension() == ".h" || entry.path().extension() == ".cpp"))
      files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  return files;
}

struct Include {
  std::string path;
  bool quoted;
  int line;
};

std::vector<Include> includes(const fs::path& file) {
  static const std::regex kInclude(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::vector<Include> out;
  std::ifstream in(file);
  std::string line;
  for (int n = 1; std::getline(in, line); ++n) {
    std::smatch m;
    if (std::regex_search(line, m, kInclude)) out.push_back({m[2].str(), m[1].str() == "\"", n});
  }
  return out;
}

TEST(Layout, EveryModuleFolderExistsWithItsLibrary) {
  for (const std::string& module : kOrder) {
    EXPECT_TRUE(fs::is_directory(sourceDir() / module)) << module;
    EXPECT_TRUE(fs::exists(sourceDir() / module / "CMakeLists.txt")) << module;
  }
}

TEST(Layout, IncludesFollowTheDataFlow) {
  for (const std::string& module : kOrder) {
    for (const fs::path& file : sources(sourceDir() / module)) {
      const std::string where = fs::relative(file, sourceDir()).string();
      for (const Include& inc : includes(file)) {
        const std::string at = where + ":" + std::to_string(inc.line) + ": " + inc.path;
        if (inc.quoted) {
          const std::string folder = inc.path.substr(0, inc.path.find('/'));
          ASSERT_NE(inc.path.find('/'), std::string::npos) << at << ": includes name their folder (\"mesh/mesh.h\")";
          EXPECT_GE(rank(folder), 0) << at << ": not a module";
          EXPECT_LE(rank(folder), rank(module))
              << at << ": " << module << " comes before " << folder << " in the data flow";
          EXPECT_TRUE(folder == module || mayUse(module).count(folder))
              << at << ": " << module << " may not use " << folder;
          if (module == "prefilter") {
            EXPECT_EQ(folder, "prefilter") << at << ": prefilter/ is pure and includes nothing of ours";
          }
        } else {
          for (const External& e : externals()) {
            if (!e.header.empty() && inc.path.rfind(e.header, 0) == 0) {
              EXPECT_TRUE(e.modules.count(module)) << at << ": " << e.name << " belongs to another folder";
            }
          }
        }
      }
    }
  }
}

// "module: lib;lib;..." per module library (tests/CMakeLists.txt writes it).
std::map<std::string, std::vector<std::string>> linkGraph() {
  std::map<std::string, std::vector<std::string>> graph;
  std::ifstream in(APLOD_LINK_GRAPH);
  std::string line;
  while (std::getline(in, line)) {
    const size_t colon = line.find(": ");
    if (colon == std::string::npos) continue;
    std::vector<std::string>& libs = graph[line.substr(0, colon)];
    std::stringstream rest(line.substr(colon + 2));
    for (std::string lib; std::getline(rest, lib, ';');)
      if (!lib.empty()) libs.push_back(lib);
  }
  return graph;
}

TEST(Layout, LibrariesLinkOnlyTheModulesBeforeThem) {
  const auto graph = linkGraph();
  ASSERT_FALSE(graph.empty()) << APLOD_LINK_GRAPH << " is missing or empty";
  for (const std::string& module : kOrder) ASSERT_TRUE(graph.count(module)) << module << " has no library";
  for (const auto& [module, libs] : graph) {
    const std::string owner = module.substr(0, module.find('_'));  // lod_cgal belongs to lod
    ASSERT_GE(rank(owner), 0) << module;
    for (const std::string& lib : libs) {
      const std::string at = module + " links " + lib;
      std::smatch m;
      static const std::regex kAplod(R"(^aplod(::|_)([a-z]+)$)");
      if (std::regex_match(lib, m, kAplod)) {
        EXPECT_GE(rank(m[2].str()), 0) << at;
        EXPECT_LT(rank(m[2].str()), rank(owner)) << at << ": only modules before " << owner;
        EXPECT_TRUE(mayUse(owner).count(m[2].str())) << at << ": " << owner << " may not use " << m[2].str();
        continue;
      }
      for (const External& e : externals()) {
        if (e.name == lib) {
          EXPECT_TRUE(e.modules.count(owner)) << at << ": " << lib << " belongs to another folder";
        }
      }
    }
  }
}

TEST(Layout, TestsMirrorTheTree) {
  for (const auto& entry : fs::directory_iterator(sourceDir() / "tests")) {
    if (!entry.is_directory()) continue;
    const std::string name = entry.path().filename().string();
    EXPECT_TRUE(rank(name) >= 0 || name == "stress" || name == "layout") << "tests/" << name << " mirrors no module";
  }
}

// clang-format-14 --dry-run --Werror over every C++ file of the repository.
TEST(Format, EveryFileFollowsClangFormat) {
  std::vector<std::string> folders = kOrder;
  folders.insert(folders.end(), {"tests", "fuzz"});
  std::string command = "clang-format-14 --style=file --dry-run --Werror";
  size_t files = 0;
  for (const std::string& folder : folders)
    for (const fs::path& file : sources(sourceDir() / folder)) {
      command += " '" + file.string() + "'";
      ++files;
    }
  ASSERT_GT(files, 100u);
  const std::string log =
      (fs::temp_directory_path() / ("aplod-format-" + std::to_string(::getpid()) + ".log")).string();
  const int status = std::system((command + " >'" + log + "' 2>&1").c_str());
  const std::string out = test::readAll(log);
  fs::remove(log);
  EXPECT_EQ(status, 0) << (out.find("not found") != std::string::npos
                               ? "clang-format-14 is not installed (scripts/packages.txt lists it)"
                               : "files differ from .clang-format (run clang-format-14 -i on them):\n" +
                                     out.substr(0, 4000));
}

}  // namespace
}  // namespace aplod
