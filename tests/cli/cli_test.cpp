// The aplod command line, run as a user runs it: exit codes, messages, outputs.
#include <fcntl.h>
#include <signal.h>
#include <spawn.h>
#include <sys/resource.h>
#include <sys/wait.h>

#include <iostream>
#include <thread>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "asset/asset_folder.h"
#include "asset/lod_selection.h"
#include "bake/map_memory.h"
#include "mesh/mesh_io.h"
#include "pipeline/memory_model.h"
#include "prefilter/texel_moments.h"
#include "tests/cli/cli_support.h"
#include "tests/test_support.h"
#include "util/image_io.h"
#include "util/memory.h"
#include "verify/sweep.h"
#include "viewer/view_state.h"

namespace aplod {
namespace {

using ::testing::HasSubstr;
using ::testing::StartsWith;

size_t lines(const std::string& text) { return std::count(text.begin(), text.end(), '\n'); }

TEST(Cli, HelpListsEveryCommand) {
  test::TempDir dir;
  const CliRun r = aplod("help", dir);
  EXPECT_EQ(r.code, 0);
  for (const char* command : {"build", "batch", "export", "sweep", "view", "bench", "info", "gen", "demo", "help"})
    EXPECT_THAT(r.out, HasSubstr("\n  " + std::string(command) + " ")) << command;
  EXPECT_THAT(r.out, HasSubstr("--threads N"));
  EXPECT_THAT(r.out, HasSubstr("--version"));
}

TEST(Cli, CommandHelpGivesDefaultsAndRanges) {
  test::TempDir dir;
  const CliRun r = aplod("help gen", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, HasSubstr("--resolution N"));
  EXPECT_THAT(r.out, HasSubstr("default 256; 16-4096"));
  EXPECT_THAT(r.out, HasSubstr("required"));
  for (const char* kind : {"bumpy-sphere", "v-grooves", "two-tone-bumps", "terrain", "brushed", "plane"})
    EXPECT_THAT(r.out, HasSubstr(kind));
  EXPECT_EQ(aplod("gen --help", dir).out, r.out);
  const CliRun info = aplod("help info", dir);
  EXPECT_THAT(info.out, HasSubstr("--roughness R"));
  EXPECT_THAT(info.out, HasSubstr("default 0.3; 0.01-1"));
}

// Every command's help is whole text: an option whose help is computed (the anisotropy
// threshold) once viewed a temporary and printed whatever memory held.
TEST(Cli, EveryCommandsHelpIsPrintableText) {
  test::TempDir dir;
  for (const char* command : {"build", "batch", "export", "sweep", "view", "bench", "info", "gen", "demo"}) {
    const CliRun r = aplod("help " + std::string(command), dir);
    EXPECT_EQ(r.code, 0) << command;
    for (char c : r.out) {
      const auto byte = static_cast<unsigned char>(c);
      ASSERT_TRUE(byte == '\n' || (byte >= 0x20 && byte < 0x7f)) << command << ": byte " << int(byte);
    }
  }
  EXPECT_THAT(aplod("help export", dir).out, HasSubstr("at least 20% nearer the moments' lobe"));
}

TEST(Cli, VersionPrintsTheVersion) {
  test::TempDir dir;
  const CliRun r = aplod("--version", dir);
  EXPECT_EQ(r.code, 0);
  EXPECT_THAT(r.out, StartsWith("aplod 0."));
}

struct UsageCase {
  const char* args;
  const char* message;
};

void PrintTo(const UsageCase& c, std::ostream* os) { *os << c.args; }

class UsageErrors : public ::testing::TestWithParam<UsageCase> {};

TEST_P(UsageErrors, ExitTwoWithTheUsageOnStderr) {
  test::TempDir dir;
  const CliRun r = aplod(GetParam().args, dir);
  EXPECT_EQ(r.code, 2);
  EXPECT_EQ(r.out, "");
  EXPECT_THAT(r.err, HasSubstr(GetParam().message));
  EXPECT_THAT(r.err, HasSubstr("usage: aplod"));
}

INSTANTIATE_TEST_SUITE_P(
    All, UsageErrors,
    ::testing::Values(
        UsageCase{"build -o a.aplod", "missing MESH"},
        UsageCase{"build m.off -o a.aplod --max-atlas 1000", "--max-atlas must be a power of two"},
        UsageCase{"build m.off -o a.aplod --simplifier meshlab", "--simplifier: unknown value 'meshlab'"},
        UsageCase{"build m.off -o a.aplod --ratio 1", "--ratio 1 is outside 0.05 to 0.95"},
        UsageCase{"build m.off -o a.aplod --ratios 0.5,0.6", "--ratios must decrease"},
        UsageCase{"build m.off -o a.aplod --ratios 0.5,1.5", "--ratios: '1.5' is not a share"},
        UsageCase{"build m.off -o a.aplod --triangles 100,x", "--triangles: 'x' is not a triangle count"},
        UsageCase{"build m.off -o a.aplod --ratios 0.5 --triangles 100", "exclude each other"},
        UsageCase{"build m.off -o a.aplod --ratios 0.5 --levels 2", "--levels goes without --ratios"},
        UsageCase{"build m.off -o a.aplod --triangles 100,10 --switch-sizes 50",
                  "--switch-sizes gives 1 sizes for 2 levels"},
        UsageCase{"build m.off -o a.aplod --switch-sizes 50,80", "--switch-sizes must decrease"},
        UsageCase{"build m.off -o a.aplod --cage 0", "--cage 0 is outside 0.1 to 100"},
        UsageCase{"build m.off -o a.aplod --max-map-bytes 1M,lots", "--max-map-bytes: 'lots' is not a size"},
        UsageCase{"build m.off -o a.aplod --target-error 1%,0.5%", "--target-error must increase"},
        UsageCase{"build m.off -o a.aplod --target-error 0.1,2%", "all in one unit"},
        UsageCase{"build m.off -o a.aplod --target-error far", "'far' is not an error"},
        UsageCase{"build m.off -o a.aplod --target-error 1% --ratios 0.5", "exclude each other"},
        UsageCase{"build m.off -o a.aplod --target-error 1%,2% --switch-sizes 50",
                  "--switch-sizes gives 1 sizes for 2 levels"},
        UsageCase{"build m.off -o a.aplod --max-map-bytes x%", "'x%' is not a share of the full mesh's"},
        UsageCase{"build m.off -o a.aplod --max-asset-bytes 50%", "--max-asset-bytes: '50%' is not a size"},
        UsageCase{"build m.off -o a.aplod --texel-density 0", "--texel-density: '0' is not a number"},
        UsageCase{"build m.off -o a.aplod --lock-border --simplifier cgal",
                  "--lock-border works with --simplifier aplod"},
        UsageCase{"info m.off --up x", "--up: unknown value 'x'"}, UsageCase{"", "no command given"},
        UsageCase{"frobnicate", "unknown command 'frobnicate'"},
        UsageCase{"help frobnicate", "unknown command 'frobnicate'"},
        UsageCase{"gen plane -o p.ply --frob 3", "unknown option '--frob'"},
        UsageCase{"gen plane -o p.ply --resolution", "--resolution needs a value"},
        UsageCase{"gen plane -o p.ply --resolution 8", "--resolution 8 is outside 16 to 4096"},
        UsageCase{"gen plane -o p.ply --resolution=ten", "--resolution expects an integer"},
        UsageCase{"gen plane", "--output is required"}, UsageCase{"gen -o p.ply", "missing KIND"},
        UsageCase{"gen cube -o p.ply", "unknown kind 'cube'"},
        UsageCase{"gen plane extra -o p.ply", "unexpected argument 'extra'"},
        UsageCase{"info m.ply --roughness 2", "--roughness 2 is outside 0.01 to 1"},
        UsageCase{"info m.ply --base-color 1,2", "three comma-separated numbers"},
        UsageCase{"info m.ply --threads 0", "--threads 0 is outside 1 to 4096"},
        UsageCase{"info m.ply --help=yes", "--help takes no value"},
        UsageCase{"build m.off -o lion.glb", "-o lion.glb names the asset folder (NAME.aplod)"},
        UsageCase{"build m.off -o lion.gltf", "for glTF use --glb lion.gltf beside it"},
        UsageCase{"build m.off -o a.aplod --glb a.gltf", "aplod writes binary glTF only"},
        UsageCase{"build m.off -o a.aplod --split", "--split goes with --glb"},
        UsageCase{"build m.off -o a.aplod --ktx2", "--ktx2 goes with --glb"},
        UsageCase{"build m.off -o a.aplod --anisotropy on", "--anisotropy goes with --glb"},
        UsageCase{"export a.aplod -o a.glb --anisotropy sometimes", "--anisotropy"},
        UsageCase{"export a.aplod -o a.gltf", "name it .glb"},
        UsageCase{"export a.aplod -o a.obj", "a glTF export is a .glb file"},
        UsageCase{"export a.aplod -o a.glb --screen 1920", "--screen: expected WIDTHxHEIGHT"},
        UsageCase{"export -o a.glb", "missing ASSET.aplod"}));

// The bake benchmark counts its bake's rays in a first bake and refuses a record of them
// that would not fit in --max-memory, naming what it needs, with nothing written; within it,
// it times the bake against Embree's replays of those rays.
TEST(Cli, BenchBakeRefusesARayRecordBeyondMaxMemory) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen bumpy-sphere -o s.ply --resolution 24", dir).code, 0);
  const CliRun refused = aplod("bench bake --no-builds --meshes s.ply --max-memory 1M --out refused", dir);
  EXPECT_EQ(refused.code, 1) << refused.err;
  EXPECT_THAT(refused.err, HasSubstr("aplod bench: s: the bake's "));
  EXPECT_THAT(refused.err, HasSubstr("rays need"));
  EXPECT_THAT(refused.err, HasSubstr("more than --max-memory 1 MiB"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("refused/bench.csv")));
  const CliRun ran = aplod("bench bake --no-builds --meshes s.ply --out ran", dir);
  ASSERT_EQ(ran.code, 0) << ran.err;
  const std::string csv = test::readAll(dir.file("ran/bench.csv"));
  EXPECT_THAT(csv, HasSubstr("bake,rays_per_s:s,"));
  EXPECT_THAT(csv, HasSubstr("bake,replay_bake_order:s,"));
}

TEST(Cli, FlagValuesAcceptBothSpellings) {
  test::TempDir dir;
  const CliRun a = aplod("gen plane -o a.ply --resolution 16", dir),
               b = aplod("gen plane --output=b.ply --resolution=16", dir);
  EXPECT_EQ(a.code, 0) << a.err;
  EXPECT_EQ(b.code, 0) << b.err;
  EXPECT_EQ(test::readAll(dir.file("a.ply")), test::readAll(dir.file("b.ply")));
}

TEST(Cli, GenEndsWithOneSummaryLine) {
  test::TempDir dir;
  const CliRun r = aplod("gen v-grooves -o g.ply --resolution 64 --threads 1", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_EQ(lines(r.out), 1u);
  EXPECT_THAT(r.out, StartsWith("gen: v-grooves, 131,072 triangles"));
  EXPECT_EQ(r.err, "");  // not a terminal: no progress line
  EXPECT_TRUE(std::filesystem::exists(dir.file("g.ply")));
}

// Mesa's llvmpipe keeps driver state until exit, which LeakSanitizer reports from unknown
// modules in the sanitizer build; the viewer commands run without the leak check (as the
// viewer tests do), everything else with it. Ignored by the normal build.
const std::string kNoLeakCheck = "ASAN_OPTIONS=detect_leaks=0 ";

// A screenshot as 8-bit RGB pixels (row 0 at the top).
DecodedPng readScreenshot(const std::string& path) {
  auto png = decodePng(test::readAll(path));
  EXPECT_TRUE(png) << path;
  return png ? std::move(png).value() : DecodedPng{};
}

// --lod N shows level N at any size: the same picture as the viewer's own choice where the
// manifest makes it choose N (its switch size raised, as one had to edit a copy of it
// before). The default screenshot fills the frame; --split shows the full mesh left of the
// divider and the level right of it, each as its own screenshot shows it.
TEST(Cli, ViewForcesALevelFillsTheFrameAndSplits) {
  test::TempDir dir;
  const std::string spot = (test::dataDir() / "spot/spot_triangulated.obj").string();
  ASSERT_EQ(aplod("build '" + spot + "' -o s.aplod", dir).code, 0);
  const std::string common = " --width 160 --height 120 --exposure 1 --screenshot ";
  auto view = [&](const std::string& args, const std::string& png) {
    const CliRun r = aplod("view s.aplod " + args + common + png, dir, kNoLeakCheck);
    EXPECT_EQ(r.code, 0) << args << ": " << r.err;
    return r;
  };
  const CliRun forced = view("--lod 1", "lod1.png");
  EXPECT_THAT(forced.out, HasSubstr("LOD 1 (1,464 triangles)"));
  EXPECT_THAT(view("", "auto.png").out, HasSubstr("LOD 0 (5,856 triangles)")) << "the frame filled: the full mesh";
  // The manifest's own choice of LOD 1 at the same size.
  nlohmann::json manifest = nlohmann::json::parse(test::readAll(dir.file("s.aplod/manifest.json")));
  manifest["lods"][1]["switch_size_px"] = 1e9;
  std::filesystem::copy(dir.file("s.aplod"), dir.file("chosen.aplod"), std::filesystem::copy_options::recursive);
  dir.write("chosen.aplod/manifest.json", manifest.dump());
  const CliRun chosen = aplod("view chosen.aplod" + common + "chosen.png", dir, kNoLeakCheck);
  ASSERT_EQ(chosen.code, 0) << chosen.err;
  EXPECT_THAT(chosen.out, HasSubstr("LOD 1 (1,464 triangles)"));
  const DecodedPng a = readScreenshot(dir.file("lod1.png")), b = readScreenshot(dir.file("chosen.png")),
                   full = readScreenshot(dir.file("auto.png"));
  ASSERT_EQ(a.pixels.size(), b.pixels.size());
  EXPECT_EQ(a.pixels, b.pixels) << "--lod 1 draws what the manifest's LOD 1 draws";
  EXPECT_NE(a.pixels, full.pixels) << "and not the full mesh";
  // Filling the frame: the object's covered rows and columns span most of the smaller side.
  int top = a.height, bottom = -1, left = a.width, right = -1;
  for (int y = 0; y < full.height; ++y)
    for (int x = 0; x < full.width; ++x) {
      const unsigned char* p = &full.pixels[(static_cast<size_t>(y) * full.width + x) * full.channels];
      if (p[0] + p[1] + p[2] > 0)
        top = std::min(top, y), bottom = std::max(bottom, y), left = std::min(left, x), right = std::max(right, x);
    }
  // 90% of the width or the height, whichever binds (up to the pixels' rounding).
  EXPECT_GE(std::max(double(bottom - top + 1) / full.height, double(right - left + 1) / full.width), 0.85)
      << "the default frames the object to fill the frame";
  EXPECT_LE(std::max(double(bottom - top + 1) / full.height, double(right - left + 1) / full.width), 0.95);
  // The split view: the full mesh's pixels left of the divider, LOD 1's right of it.
  view("--lod 1 --split --split-at 0.5", "split.png");
  const DecodedPng split = readScreenshot(dir.file("split.png"));
  ASSERT_EQ(split.pixels.size(), a.pixels.size());
  const int divider = 80;
  size_t left_same = 0, right_same = 0, left_n = 0, right_n = 0, white = 0;
  for (int y = 0; y < split.height; ++y)
    for (int x = 0; x < split.width; ++x) {
      const size_t i = (static_cast<size_t>(y) * split.width + x) * split.channels;
      auto same = [&](const DecodedPng& other) {
        return std::equal(split.pixels.begin() + long(i), split.pixels.begin() + long(i + 3),
                          other.pixels.begin() + long(i));
      };
      if (x < divider - 1) left_same += same(full), ++left_n;
      if (x > divider) right_same += same(a), ++right_n;
      if (x == divider - 1 || x == divider) white += split.pixels[i] == 255 && split.pixels[i + 1] == 255;
    }
  EXPECT_EQ(left_same, left_n) << "left of the divider: the full mesh";
  EXPECT_EQ(right_same, right_n) << "right of it: LOD 1";
  EXPECT_EQ(white, 2u * split.height) << "the divider: two white columns";
  const CliRun bad = aplod("view s.aplod --lod 2 --screenshot x.png", dir, kNoLeakCheck);
  EXPECT_EQ(bad.code, 2);
  EXPECT_THAT(bad.err, HasSubstr("--lod '2': the asset has levels 0 to 1 (or auto)"));
}

TEST(Cli, ViewRendersEveryVariantHeadlessAndNamesBadInput) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen two-tone-bumps -o t.ply --resolution 32", dir).code, 0);
  ASSERT_EQ(aplod("build t.ply -o t.aplod --threads 2", dir).code, 0);
  for (const char* variant : {"V0", "V1", "V2", "V3", "V4", "V5", "moments"}) {
    const std::string png = std::string("v_") + variant + ".png";
    const CliRun r = aplod(
        std::string("view t.aplod --variant ") + variant + " --size 40 --width 64 --height 48 --screenshot " + png, dir,
        kNoLeakCheck);
    EXPECT_EQ(r.code, 0) << variant << ": " << r.err;
    EXPECT_THAT(r.out, HasSubstr(" px, ")) << variant;
    EXPECT_GT(std::filesystem::file_size(dir.file(png)), 100u) << variant;
  }
  const CliRun missing = aplod("view nothing.aplod --screenshot x.png", dir, kNoLeakCheck);
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("nothing.aplod"));
  std::filesystem::create_directories(dir.path() / "bad.aplod");
  dir.write("bad.aplod/manifest.json", "{\"format\": \"aplod\", \"version\": ");
  const CliRun corrupt = aplod("view bad.aplod --screenshot x.png", dir, kNoLeakCheck);
  EXPECT_EQ(corrupt.code, 1);
  EXPECT_THAT(corrupt.err, HasSubstr("manifest.json"));
  EXPECT_EQ(lines(corrupt.err), 1u);
  EXPECT_FALSE(std::filesystem::exists(dir.file("x.png")));
  EXPECT_EQ(aplod("view t.aplod --variant V9 --screenshot x.png", dir).code, 2);
  EXPECT_EQ(aplod("view t.aplod --view 1:2:3 --screenshot x.png", dir).code, 2);
}

// The window itself (GLFW, ImGui), where xvfb-run is installed: a few frames and the last
// one captured.
TEST(Cli, ViewOpensAWindowUnderXvfb) {
  if (!std::filesystem::exists("/usr/bin/xvfb-run")) GTEST_SKIP() << "xvfb-run is not installed";
  test::TempDir dir;
  ASSERT_EQ(aplod("gen bumpy-sphere -o b.ply --resolution 32", dir).code, 0);
  ASSERT_EQ(aplod("build b.ply -o b.aplod --threads 2", dir).code, 0);
  const std::string command = "cd '" + dir.path().string() + "' && " + kNoLeakCheck +
                              "xvfb-run -a '" APLOD_BINARY
                              "' view b.aplod --frames 3 --width 320 --height 240 --screenshot w.png > out.txt 2>&1";
  EXPECT_EQ(std::system(command.c_str()), 0) << test::readAll(dir.file("out.txt"));
  EXPECT_GT(std::filesystem::file_size(dir.file("w.png")), 1000u);
  // The window's split view and magnifier: the divider two white columns at --split-at
  // (under the overlay's panel at the top), the magnifier's inset framed in white in the
  // bottom-right corner (8 x 32 pixels, 10 from the edges, a 2-pixel frame).
  const std::string split = "cd '" + dir.path().string() + "' && " + kNoLeakCheck +
                            "xvfb-run -a '" APLOD_BINARY
                            "' view b.aplod --lod 1 --split --split-at 0.25 --magnifier --frames 3 --width 640 "
                            "--height 480 --screenshot s.png > out.txt 2>&1";
  ASSERT_EQ(std::system(split.c_str()), 0) << test::readAll(dir.file("out.txt"));
  const DecodedPng shot = readScreenshot(dir.file("s.png"));
  ASSERT_EQ(shot.width, 640);
  auto white = [&](int x, int y) {
    const unsigned char* p = &shot.pixels[(static_cast<size_t>(y) * shot.width + x) * shot.channels];
    return p[0] == 255 && p[1] == 255 && p[2] == 255;
  };
  int divider_rows = 0;
  for (int y = 300; y < 480; ++y) divider_rows += white(159, y) && white(160, y);
  EXPECT_EQ(divider_rows, 180) << "the divider at a quarter of the width";
  // The frame's bottom edge (rows 470 and 471, top first) and right edge (columns 630 and
  // 631); its top edge may lie under the overlay's panel.
  int bottom_edge = 0, right_edge = 0;
  for (int x = 372; x < 632; ++x) bottom_edge += white(x, 470) && white(x, 471);
  for (int y = 212; y < 472; ++y) right_edge += white(630, y) && white(631, y);
  EXPECT_EQ(bottom_edge, 260) << "the magnifier's frame";
  EXPECT_EQ(right_edge, 260) << "the magnifier's frame";
}

TEST(Cli, SweepWritesTheCsvAndReportAndNamesBadInput) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen plane -o p.ply --resolution 16", dir).code, 0);
  ASSERT_EQ(aplod("build p.ply -o p.aplod --threads 2", dir).code, 0);
  const CliRun r = aplod(
      "sweep p.aplod --sizes 32,8 --view 0:90 --view 45:30 --light 10:60 --variants V0,V3 --max-res 24 --out s", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("sweep: reference 32 px, view 0:90, light 10:60"));
  EXPECT_THAT(r.out, HasSubstr("8 rows, 4 references (0 from the cache)"));
  EXPECT_TRUE(r.out.size() > 11 && r.out.substr(r.out.size() - 11) == "index.html\n") << "the report's path comes last";
  EXPECT_TRUE(std::filesystem::exists(dir.file("s/sweep.csv")));
  const CliRun again = aplod(
      "sweep p.aplod --sizes 32,8 --view 0:90 --view 45:30 --light 10:60 --variants V0,V3 --max-res 24 --out s", dir);
  EXPECT_THAT(again.out, HasSubstr("4 references (4 from the cache)"));

  const CliRun missing = aplod("sweep nothing.aplod", dir);
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("nothing.aplod"));
  EXPECT_EQ(lines(missing.err), 1u);
  EXPECT_EQ(aplod("sweep p.aplod --view 10", dir).code, 2);
  EXPECT_EQ(aplod("sweep p.aplod --view 10:95", dir).code, 2);
  EXPECT_EQ(aplod("sweep p.aplod --variants V9", dir).code, 2);
  EXPECT_EQ(aplod("sweep p.aplod --sizes 0", dir).code, 2);
}

TEST(Cli, InfoReportsAMeshAndWritesJson) {
  test::TempDir dir;
  const std::string mesh = (test::dataDir() / "cgal/eight.off").string();
  const CliRun r = aplod("info '" + mesh + "' --roughness 0.5 --json info.json", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("vertices    315"));
  EXPECT_THAT(r.out, HasSubstr("genus 2"));
  const std::string last = r.out.substr(r.out.rfind('\n', r.out.size() - 2) + 1);
  EXPECT_THAT(last, StartsWith("info: " + mesh + ": 315 vertices, 634 triangles, 1 component, closed, genus 2"));
  const nlohmann::json j = nlohmann::json::parse(test::readAll(dir.file("info.json")));
  EXPECT_EQ(j["triangles"], 634);
  EXPECT_EQ(j["topology"]["genus"], std::vector<int>{2});
  EXPECT_EQ(j["topology"]["closed"], true);
  EXPECT_FLOAT_EQ(j["material"]["roughness"].get<float>(), 0.5f);
}

TEST(Cli, MaterialFileAndFlags) {
  test::TempDir dir;
  dir.write("m.json", R"({"roughness": 0.2, "metallic": 1, "base_color": [0.9, 0.5, 0.1]})");
  const std::string mesh = "'" + (test::dataDir() / "cgal/tetrahedron.off").string() + "'";
  ASSERT_EQ(aplod("info " + mesh + " --material m.json --metallic 0.25 --json j.json", dir).code, 0);
  const nlohmann::json j = nlohmann::json::parse(test::readAll(dir.file("j.json")));
  EXPECT_FLOAT_EQ(j["material"]["roughness"].get<float>(), 0.2f);  // from the file
  EXPECT_FLOAT_EQ(j["material"]["metallic"].get<float>(), 0.25f);  // the flag wins
  EXPECT_FLOAT_EQ(j["material"]["base_color"][2].get<float>(), 0.1f);
  dir.write("bad.json", R"({"roughness": 7})");
  const CliRun bad = aplod("info " + mesh + " --material bad.json", dir);
  EXPECT_EQ(bad.code, 1);
  EXPECT_THAT(bad.err, HasSubstr("bad.json: roughness must be in [0.01, 1]"));
}

// Every malformed input: exit 1, one line on stderr naming the file, nothing on stdout,
// no output file.
TEST(Cli, BadInputGivesOneLineAndWritesNothing) {
  test::TempDir dir;
  dir.write("empty.obj", "");
  dir.write("nan.ply",
            "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\nnan 1 0\n0 1 0\n3 0 1 2\n");
  dir.write("range.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n");
  std::filesystem::create_directory(dir.path() / "folder.off");
  for (const char* file : {"empty.obj", "nan.ply", "range.obj", "folder.off", "missing.stl"}) {
    const CliRun r = aplod(std::string("info ") + file + " --json out.json", dir);
    EXPECT_EQ(r.code, 1) << file;
    EXPECT_EQ(r.out, "") << file;
    EXPECT_EQ(lines(r.err), 1u) << file << ": " << r.err;
    EXPECT_THAT(r.err, StartsWith(std::string("aplod info: ") + file + ": ")) << file;
    EXPECT_FALSE(std::filesystem::exists(dir.file("out.json"))) << file;
  }
}

TEST(Cli, GenRefusesAnUnwritablePathAndLeavesNothing) {
  test::TempDir dir;
  const CliRun r = aplod("gen plane -o no/such/dir/p.ply --resolution 16", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("no/such/dir/p.ply"));
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir.path()), {}), 0);
}

TEST(Cli, DemoRunsAndSaysWhatItDid) {
  test::TempDir dir;
  const CliRun r = aplod("demo --out d --resolution 16", dir);
  EXPECT_EQ(r.code, 0) << r.err;
  EXPECT_THAT(r.out, HasSubstr("demo: 6 test surfaces generated and reloaded, 7 bundled meshes loaded, 2 assets built, "
                               "1 sweep, 0 problems"));
  EXPECT_TRUE(isAssetFolder(dir.file("d/spot.aplod")));
  EXPECT_TRUE(isAssetFolder(dir.file("d/armadillo.aplod")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("d/spot.glb")));
  EXPECT_TRUE(std::filesystem::exists(dir.file("d/armadillo.glb")));
  EXPECT_THAT(r.out, HasSubstr("  export: "));
  EXPECT_THAT(r.out, HasSubstr("bake: lod 1: "));  // the assets' maps
  EXPECT_THAT(r.out, HasSubstr("distance sweep of "));
  // The last line is the sweep report's path.
  const std::string last = r.out.substr(r.out.rfind('\n', r.out.size() - 2) + 1);
  EXPECT_EQ(last, dir.file("d/armadillo-sweep/index.html") + "\n");
  EXPECT_TRUE(std::filesystem::exists(dir.file("d/armadillo-sweep/sweep.csv")));
  for (const char* kind : {"bumpy-sphere", "v-grooves", "two-tone-bumps", "terrain", "brushed", "plane"})
    EXPECT_TRUE(std::filesystem::exists(dir.path() / "d" / (std::string(kind) + ".ply"))) << kind;
}

// aplod export and build --glb: the GLB and its summary line; bad input exits 1 naming the
// file, with nothing written.
TEST(Cli, ExportWritesAGlbAndNamesBadInput) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen bumpy-sphere -o s.ply --resolution 24", dir).code, 0);
  const CliRun build = aplod("build s.ply -o s.aplod --min-triangles 100 --glb s.glb --split", dir);
  ASSERT_EQ(build.code, 0) << build.err;
  EXPECT_THAT(build.out, HasSubstr("export: s.aplod: 3 LODs, textures "));
  EXPECT_THAT(build.out, HasSubstr("-> s.glb (and 3 per-LOD files)"));
  for (const char* f : {"s.glb", "s_LOD0.glb", "s_LOD1.glb", "s_LOD2.glb"})
    EXPECT_TRUE(std::filesystem::exists(dir.path() / f)) << f;
  const CliRun again = aplod("export s.aplod -o t.glb --screen 1280x720", dir);
  ASSERT_EQ(again.code, 0) << again.err;
  EXPECT_EQ(lines(again.out), 1u);
  EXPECT_TRUE(std::filesystem::exists(dir.path() / "t.glb"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "t_LOD0.glb"));
  const CliRun ktx2 = aplod("export s.aplod -o k.glb --ktx2 --anisotropy on", dir);
  ASSERT_EQ(ktx2.code, 0) << ktx2.err;
  EXPECT_THAT(ktx2.out, HasSubstr(" anisotropic, "));
  EXPECT_THAT(ktx2.out, HasSubstr("-> k.glb (and 6 KTX2 textures)"));  // normal, roughness, anisotropy for 2 LODs
  for (const char* f : {"k_LOD1_normal.ktx2", "k_LOD2_occlusion_roughness_metallic.ktx2", "k_LOD2_anisotropy.ktx2"})
    EXPECT_TRUE(std::filesystem::exists(dir.path() / f)) << f;

  const CliRun missing = aplod("export nothing.aplod -o n.glb", dir);
  EXPECT_EQ(missing.code, 1);
  EXPECT_THAT(missing.err, HasSubstr("nothing.aplod"));
  EXPECT_EQ(lines(missing.err), 1u);
  // A half-written asset: a folder without its manifest.
  std::filesystem::create_directories(dir.path() / "half.aplod");
  dir.write("half.aplod/lod_0.ply", "ply\n");
  const CliRun half = aplod("export half.aplod -o h.glb", dir);
  EXPECT_EQ(half.code, 1);
  EXPECT_THAT(half.err, HasSubstr("half.aplod"));
  const CliRun nowhere = aplod("export s.aplod -o no/such/folder.glb", dir);
  EXPECT_EQ(nowhere.code, 1);
  EXPECT_THAT(nowhere.err, HasSubstr("does not exist"));
  for (const char* f : {"n.glb", "h.glb"}) EXPECT_FALSE(std::filesystem::exists(dir.path() / f)) << f;
}

TEST(Cli, BuildWritesAnAssetThatInfoDescribes) {
  test::TempDir dir;
  const std::string mesh = "'" + (test::dataDir() / "cgal/mushroom.off").string() + "'";
  const CliRun build = aplod("build " + mesh + " -o m.aplod --min-triangles 100 --hausdorff-samples 5000", dir);
  ASSERT_EQ(build.code, 0) << build.err;
  const std::string last = build.out.substr(build.out.rfind('\n', build.out.size() - 2) + 1);
  EXPECT_THAT(last, StartsWith("build: "));
  EXPECT_THAT(last, HasSubstr("3 LODs (4,608 / "));  // 4,608 -> ~1,152 -> ~288; 72 would be below 100
  const CliRun info = aplod("info m.aplod --json m.json", dir);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("lod 2 "));
  EXPECT_THAT(info.out, HasSubstr("used at"));
  const nlohmann::json j = nlohmann::json::parse(test::readAll(dir.file("m.json")));
  EXPECT_EQ(j["format"], "aplod");
  EXPECT_EQ(j["lods"].size(), 3u);
  // Again without --force: refused, the asset untouched.
  const CliRun again = aplod("build " + mesh + " -o m.aplod", dir);
  EXPECT_EQ(again.code, 1);
  EXPECT_THAT(again.err, HasSubstr("m.aplod: already exists (use --force to replace it)"));
  EXPECT_EQ(lines(again.err), 1u);
  // The build printed one bake line per coarse LOD; every map it lists is a file.
  EXPECT_THAT(build.out, HasSubstr("bake: lod 1: "));
  EXPECT_THAT(build.out, HasSubstr("bake: lod 2: "));
  for (const auto& lod : j["lods"])
    for (const auto& map : lod["maps"])
      EXPECT_TRUE(std::filesystem::exists(dir.path() / "m.aplod" / map["file"].get<std::string>()));
  // The bake alone, with every map: four files per coarse LOD.
  const CliRun bake = aplod("build --stage bake -o m.aplod --maps all --samples 2", dir);
  ASSERT_EQ(bake.code, 0) << bake.err;
  EXPECT_THAT(bake.out, HasSubstr("kept normal_moments, color, color_normal, horizon, material; skipped none"));
  for (int lod = 1; lod <= 2; ++lod)
    for (const char* map : {"normal_moments", "color", "color_normal", "horizon"})
      EXPECT_TRUE(std::filesystem::exists(dir.path() / "m.aplod" / ("lod_" + std::to_string(lod) + "_" + map + ".exr")))
          << lod << map;
  const CliRun listed = aplod("build --stage bake -o m.aplod --maps color,horizon", dir);
  ASSERT_EQ(listed.code, 0) << listed.err;
  EXPECT_THAT(listed.out, HasSubstr("kept color, horizon; skipped normal_moments, color_normal"));
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "m.aplod" /
                                       "lod_1_normal_moments.exr"));  // the old asset's maps went with it
  const CliRun wrong = aplod("build --stage bake -o m.aplod --maps color,bumps", dir);
  EXPECT_EQ(wrong.code, 2);
  EXPECT_THAT(wrong.err, HasSubstr("--maps: unknown map 'bumps'"));
  const CliRun atlas = aplod("build --stage atlas -o m.aplod --gutter 2", dir);
  EXPECT_EQ(atlas.code, 0) << atlas.err;
  EXPECT_THAT(atlas.out, HasSubstr("bake: lod 2: "));
}

// SIGKILL at several points of a --force rebuild: the asset folder always holds a whole
// asset, the old one or the new one, never a mix or half of one.
TEST(Cli, KilledBuildLeavesTheOldAssetOrTheNew) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen bumpy-sphere -o big.ply --resolution 384", dir).code, 0);
  const std::string small = "'" + (test::dataDir() / "cgal/eight.off").string() + "'";
  ASSERT_EQ(aplod("build " + small + " -o a.aplod --min-triangles 100", dir).code, 0);
  const std::string out = dir.file("a.aplod"), big = dir.file("big.ply");
  for (int delay_ms : {50, 200, 600, 1200, 2500}) {
    const pid_t pid = spawnAplod({"build", big, "-o", out, "--force", "--min-triangles", "2000"});
    ASSERT_GT(pid, 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(delay_ms));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    auto asset = readAsset(out);
    ASSERT_TRUE(asset) << "after a kill at " << delay_ms << " ms: " << asset.error().message;
    const size_t source = asset.value().manifest.source.triangles;
    EXPECT_TRUE(source == 634 || source == 3 * 192 * 192) << source;
  }
}

}  // namespace
}  // namespace aplod

namespace aplod {
namespace {

// The same mesh and flags give the same bytes in every mesh and map file, whatever the
// thread count: texels are baked in tiles, each from its own seeded samples alone.
// The controls per level: triangle counts, switch sizes given (the atlas as fine as a pixel
// there), the cage, and the file's up axis and scale, all recorded in the manifest.
// What a GPU holds of a level's maps, from the manifest's atlas and map entries: each map's
// channels at its precision over every MIP level it stores (sides halved, rounded down).
// Bytes per texel of one map entry: 1 an 8-bit channel, 2 a half one, 4 a float one
// ("precision" one name for every channel, or one per channel).
uint64_t channelBytes(const nlohmann::json& map) {
  const auto bytes = [](const nlohmann::json& name) -> uint64_t {
    return name == "unorm8" || name == "snorm8" ? 1 : name == "half" ? 2 : 4;
  };
  const nlohmann::json& p = map["precision"];
  if (p.is_string()) return map["channels"].size() * bytes(p);
  uint64_t sum = 0;
  for (const auto& c : p) sum += bytes(c);
  return sum;
}

uint64_t mapBytesOf(const nlohmann::json& l) {
  uint64_t bytes = 0;
  for (const auto& map : l["maps"])
    for (int level = 0; level < map["levels"].get<int>(); ++level)
      bytes += channelBytes(map) * uint64_t(std::max(1, l["atlas"]["width"].get<int>() >> level)) *
               uint64_t(std::max(1, l["atlas"]["height"].get<int>() >> level));
  return bytes;
}

// --max-map-bytes holds each level's maps to a share of the full mesh's bytes or to a size,
// by coarser texels where needed (and says how much coarser); where that would take texels
// more than 3x coarser, or no atlas of a level is small enough, it has no maps and says why. --max-asset-bytes holds
// the whole asset;
// --no-maps-below leaves the levels used only below a size without maps; --texel-density
// sets the texel.
TEST(Cli, BuildHoldsTheMapsToTheirBudget) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen bumpy-sphere -o s.ply --resolution 48", dir).code, 0);
  // At --pixel-error 0.5, where both levels' maps are well above the smallest their charts
  // allow, so that each budget below has room to act.
  const std::string common = " --levels 2 --hausdorff-samples 5000 --samples 1 --pixel-error 0.5";
  auto manifest = [&](const std::string& name) {
    return nlohmann::json::parse(test::readAll(dir.file(name + "/manifest.json")));
  };
  ASSERT_EQ(aplod("build s.ply -o free.aplod" + common, dir).code, 0);
  const nlohmann::json free = manifest("free.aplod");
  const uint64_t mesh = free["lods"][0]["mesh_gpu_bytes"].get<uint64_t>();
  // A third of level 1's maps, as a share of the full mesh: texels about 1.7x coarser,
  // within the 3x a budget may coarsen them (kMaxBudgetTexelScale).
  const uint64_t free_bytes = mapBytesOf(free["lods"][1]);
  ASSERT_FALSE(free["lods"][1]["maps"].empty());
  const double percent = 100.0 * double(free_bytes) / 3 / double(mesh);
  const CliRun cut = aplod("build s.ply -o cut.aplod --max-map-bytes " + std::to_string(percent) + "%" + common, dir);
  ASSERT_EQ(cut.code, 0) << cut.err;
  EXPECT_THAT(cut.out, HasSubstr("x coarser to keep the maps within"));
  const CliRun described = aplod("info cut.aplod", dir);
  ASSERT_EQ(described.code, 0) << described.err;
  EXPECT_THAT(described.out, HasSubstr("x coarser for it)"));
  EXPECT_THAT(described.out, HasSubstr("; maps held to "));
  const nlohmann::json h = manifest("cut.aplod");
  for (int i = 1; i <= 2; ++i) {
    const nlohmann::json& l = h["lods"][i];
    EXPECT_NEAR(double(l["max_map_bytes"].get<uint64_t>()), percent / 100 * double(mesh), 1.0) << i;  // rounded up
    EXPECT_LE(mapBytesOf(l), l["max_map_bytes"].get<uint64_t>()) << i;
    EXPECT_EQ(l["map_gpu_bytes"].get<uint64_t>(), mapBytesOf(l)) << i;
    EXPECT_FALSE(l["maps"].empty()) << i;
    // Coarser texels, as much as the manifest says, than the same level without a budget.
    const double scale = l["budget_texel_scale"].get<double>();
    const double before = free["lods"][i]["atlas"]["texel_size"].get<double>();
    if (mapBytesOf(free["lods"][i]) > l["max_map_bytes"].get<uint64_t>()) {
      EXPECT_GT(scale, 1) << i;
      EXPECT_LE(scale, 3) << i;
      EXPECT_NEAR(l["atlas"]["texel_size"].get<double>(), before * scale, 1e-9 * before) << i;
    } else {
      EXPECT_EQ(scale, 1) << i;
    }
  }
  EXPECT_GT(h["lods"][1]["budget_texel_scale"].get<double>(), 1);
  // Sizes per level; a budget that would need texels more than 3x coarser: no maps, and why.
  const CliRun sized =
      aplod("build s.ply -o sized.aplod --max-map-bytes " + std::to_string(free_bytes / 3) + ",1K" + common, dir);
  ASSERT_EQ(sized.code, 0) << sized.err;
  const nlohmann::json z = manifest("sized.aplod");
  EXPECT_LE(mapBytesOf(z["lods"][1]), free_bytes / 3);
  EXPECT_FALSE(z["lods"][1]["maps"].empty());
  EXPECT_TRUE(z["lods"][2]["maps"].empty());
  bool said = false;
  for (const auto& skipped : z["lods"][2]["skipped"])
    said = said || skipped["reason"].get<std::string>().find("over --max-map-bytes: ") == 0;
  EXPECT_TRUE(said) << z["lods"][2]["skipped"].dump();
  // The whole asset: every mesh and map together.
  const uint64_t meshes =
      mesh + free["lods"][1]["mesh_gpu_bytes"].get<uint64_t>() + free["lods"][2]["mesh_gpu_bytes"].get<uint64_t>();
  const uint64_t total = meshes + free_bytes / 3;
  const CliRun whole = aplod("build s.ply -o whole.aplod --max-asset-bytes " + std::to_string(total) + common, dir);
  ASSERT_EQ(whole.code, 0) << whole.err;
  const nlohmann::json w = manifest("whole.aplod");
  EXPECT_LE(meshes + mapBytesOf(w["lods"][1]) + mapBytesOf(w["lods"][2]), total);
  EXPECT_FALSE(w["lods"][1]["maps"].empty());
  // --no-maps-below: between the two levels' switch sizes, only the coarser goes without.
  const double between =
      0.5 * (free["lods"][1]["switch_size_px"].get<double>() + free["lods"][2]["switch_size_px"].get<double>());
  const CliRun small = aplod("build s.ply -o small.aplod --no-maps-below " + std::to_string(between) + common, dir);
  ASSERT_EQ(small.code, 0) << small.err;
  const nlohmann::json b = manifest("small.aplod");
  EXPECT_FALSE(b["lods"][1]["maps"].empty());
  EXPECT_TRUE(b["lods"][2]["maps"].empty());
  ASSERT_EQ(b["lods"][2]["skipped"].size(), kMapKindCount);
  EXPECT_THAT(b["lods"][2]["skipped"][0]["reason"].get<std::string>(), HasSubstr("(--no-maps-below)"));
  // --texel-density: texels per unit, one for both levels (finer by less than 2 where the
  // rounded-up sides leave room).
  ASSERT_EQ(aplod("build s.ply -o dense.aplod --texel-density 20" + common, dir).code, 0);
  const nlohmann::json d = manifest("dense.aplod");
  for (int i = 1; i <= 2; ++i) {
    const double texel = d["lods"][i]["atlas"]["texel_size"].get<double>();
    EXPECT_LE(texel, 1 / 20.0 * (1 + 1e-9)) << i;
    EXPECT_GT(texel, 1 / 40.0) << i;
  }
}

TEST(Cli, BuildTakesTargetsAndSwitchSizesPerLevel) {
  test::TempDir dir;
  const std::string mesh = "'" + (test::dataDir() / "cgal/mushroom.off").string() + "'";
  const CliRun build = aplod("build " + mesh +
                                 " -o m.aplod --triangles 1000,250 --switch-sizes 100,25 --cage 3 --up y --scale 2"
                                 " --hausdorff-samples 5000 --samples 2",
                             dir);
  ASSERT_EQ(build.code, 0) << build.err;
  const nlohmann::json m = nlohmann::json::parse(test::readAll(dir.file("m.aplod/manifest.json")));
  EXPECT_EQ(m["switch_sizes"], "given");
  EXPECT_EQ(m["source"]["up"], "y");
  EXPECT_EQ(m["source"]["scale"], 2.0);
  EXPECT_EQ(m["bake"]["cage"], 3.0);
  ASSERT_EQ(m["lods"].size(), 3u);
  const double diameter = 2 * m["bounding_sphere"]["radius"].get<double>();
  const double sizes[] = {100, 25};
  for (int i = 1; i <= 2; ++i) {
    const nlohmann::json& l = m["lods"][i];
    EXPECT_EQ(l["target_triangles"], i == 1 ? 1000 : 250);
    EXPECT_EQ(l["switch_size_px"], sizes[i - 1]);
    // A texel is asked to be a pixel at the switch size (above the floor of a quarter of
    // the full mesh's mean edge at these sizes); rounding the atlas's sides up makes it
    // finer by less than 2.
    const double texel = l["atlas"]["texel_size"].get<double>(), pixel = diameter / sizes[i - 1];
    EXPECT_LE(texel, pixel * (1 + 1e-9)) << i;
    EXPECT_GT(texel, pixel / 2) << i;
  }
  // What a GPU holds: the maps with their MIP levels, the mesh as float vertex buffers and
  // 32-bit indices; info gives their ratio.
  for (int i = 1; i <= 2; ++i) {
    const nlohmann::json& l = m["lods"][i];
    EXPECT_EQ(l["map_gpu_bytes"].get<uint64_t>(), mapBytesOf(l)) << i;
    EXPECT_EQ(l["mesh_gpu_bytes"].get<uint64_t>(),
              32 * l["vertices"].get<uint64_t>() + 12 * l["triangles"].get<uint64_t>())
        << i;
  }
  const CliRun described = aplod("info m.aplod", dir);
  ASSERT_EQ(described.code, 0) << described.err;
  EXPECT_THAT(described.out, HasSubstr("x the full mesh's"));
  // The atlas stage again: the same texel sizes, from the given sizes.
  const CliRun atlas = aplod("build --stage atlas -o m.aplod --samples 2", dir);
  ASSERT_EQ(atlas.code, 0) << atlas.err;
  const nlohmann::json again = nlohmann::json::parse(test::readAll(dir.file("m.aplod/manifest.json")));
  for (int i = 1; i <= 2; ++i)
    EXPECT_EQ(again["lods"][i]["atlas"]["texel_size"], m["lods"][i]["atlas"]["texel_size"]) << i;
  // info reads the mesh the same way and says so.
  const CliRun info = aplod("info " + mesh + " --up y --scale 2 --json i.json", dir);
  ASSERT_EQ(info.code, 0) << info.err;
  EXPECT_THAT(info.out, HasSubstr("+Y, turned to aplod's +Z (--up)"));
  const nlohmann::json i = nlohmann::json::parse(test::readAll(dir.file("i.json")));
  EXPECT_EQ(i["up"], "y");
  const CliRun plain = aplod("info " + mesh + " --json p.json", dir);
  ASSERT_EQ(plain.code, 0) << plain.err;
  const nlohmann::json p = nlohmann::json::parse(test::readAll(dir.file("p.json")));
  // --scale 2 doubles the diagonal; float positions round it by a few ulps.
  EXPECT_NEAR(i["bounds"]["diagonal"].get<double>(), 2 * p["bounds"]["diagonal"].get<double>(),
              1e-6 * p["bounds"]["diagonal"].get<double>());
}

TEST(Cli, BuildIsBitIdenticalAcrossThreadCounts) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen two-tone-bumps -o t.ply --resolution 96", dir).code, 0);
  const CliRun one = aplod("build t.ply -o one.aplod --maps all --hausdorff-samples 20000 --threads 1", dir);
  ASSERT_EQ(one.code, 0) << one.err;
  const CliRun two = aplod("build t.ply -o two.aplod --maps all --hausdorff-samples 20000 --threads 2", dir);
  ASSERT_EQ(two.code, 0) << two.err;
  size_t files = 0;
  for (const auto& entry : std::filesystem::directory_iterator(dir.path() / "one.aplod")) {
    const std::string name = entry.path().filename().string();
    if (name == "manifest.json") continue;  // it records the seconds each bake took
    ++files;
    EXPECT_TRUE(test::readAll(entry.path().string()) == test::readAll((dir.path() / "two.aplod" / name).string()))
        << name << " differs";
  }
  EXPECT_GE(files, 3u + 3 * 4);  // lod_0..3.ply and four maps for each coarse LOD
}

}  // namespace
}  // namespace aplod

namespace aplod {
namespace {

// The address sanitizer's shadow memory and quarantine inflate every process's footprint:
// peak memory is only compared with the estimates in an uninstrumented build.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

struct MeasuredRun {
  int code = -1;
  std::string err;
  uint64_t peak_bytes = 0;  // the process's largest resident set
};

// Runs `aplod ARGS` (each a whole argument, paths absolute) and measures its peak memory.
MeasuredRun measuredAplod(const std::vector<std::string>& args, const test::TempDir& dir) {
  const std::string err = dir.file(".stderr");
  MeasuredRun r;
  const pid_t pid = spawnAplod(args, err);
  if (pid == 0) return r;
  int status = 0;
  struct rusage usage {};
  ::wait4(pid, &status, 0, &usage);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  r.err = test::readAll(err);
  r.peak_bytes = uint64_t(usage.ru_maxrss) * 1024;  // kilobytes on Linux
  return r;
}

// The build's memory estimate (lod/memory_budget.h) for the asset it wrote: the mesh
// stages, or the held memory plus the largest LOD's maps.
uint64_t estimatedPeak(const std::string& mesh, const std::string& asset_path) {
  auto full = loadMesh(mesh);
  auto asset = readAsset(asset_path);
  if (!full || !asset) return 0;
  uint64_t maps = 0;
  for (const AssetLod& l : asset.value().manifest.lods) {
    std::array<int, kMapKindCount> channels{};
    for (const MapEntry& m : l.maps)
      for (size_t k = 0; k < kMapKinds.size(); ++k)
        if (m.name == mapName(kMapKinds[k])) channels[k] = static_cast<int>(m.channels.size());
    if (l.atlas) maps = std::max(maps, estimateMapMemory(l.atlas->width, l.atlas->height, channels));
  }
  return std::max(estimateMeshMemory(full.value(), asset.value().manifest.hausdorff_samples),
                  estimateHeldMemory(full.value()) + maps);
}

// The oracle of the memory model: the peak resident set of real builds, one dominated by
// the mesh (small atlases) and one by the maps (all four at 2048 x 1024). The estimate must
// bound the peak (so that a build under --max-memory stays under it) without being loose:
// within 1.5x, the room kept in the model's base and its per-triangle figure.
TEST(Cli, MemoryEstimateBoundsTheMeasuredPeak) {
  if (kSanitized) GTEST_SKIP() << "peak memory is not comparable under AddressSanitizer";
  test::TempDir dir;
  ASSERT_EQ(aplod("gen bumpy-sphere -o s.ply --resolution 192", dir).code, 0);
  const std::string mesh = dir.file("s.ply"), out = dir.file("s.aplod");
  for (const std::vector<std::string>& flags :
       {std::vector<std::string>{"--maps", "normal_moments", "--max-atlas", "256"},
        std::vector<std::string>{"--maps", "all", "--max-atlas", "2048", "--samples", "1"}}) {
    std::vector<std::string> args = {"build", mesh, "-o", out, "--force"};
    args.insert(args.end(), flags.begin(), flags.end());
    const MeasuredRun run = measuredAplod(args, dir);
    ASSERT_EQ(run.code, 0) << run.err;
    const uint64_t estimate = estimatedPeak(mesh, out);
    std::cout << "--maps " << flags[1] << ": estimated " << memoryText(estimate) << ", measured "
              << memoryText(run.peak_bytes) << "\n";
    EXPECT_GE(estimate, run.peak_bytes) << flags[1] << ": estimated " << memoryText(estimate) << ", measured "
                                        << memoryText(run.peak_bytes);
    EXPECT_LE(double(estimate), 1.5 * double(run.peak_bytes))
        << flags[1] << ": estimated " << memoryText(estimate) << ", measured " << memoryText(run.peak_bytes);
  }
}

// --max-memory refuses, with the file and the figures in the message, a mesh too big to
// simplify, maps too big to bake (known before the bake with --maps all; after map
// selection with auto), each before allocating what it refuses: the refused process's peak
// stays under the limit, and an existing asset is left as it was.
TEST(Cli, MaxMemoryRefusesWhatWouldNotFit) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen bumpy-sphere -o s.ply --resolution 192", dir).code, 0);
  const std::string mesh = dir.file("s.ply"), out = dir.file("s.aplod");
  ASSERT_EQ(aplod("build s.ply -o s.aplod --max-atlas 256 --samples 1", dir).code, 0);
  const std::string before = test::readAll(dir.file("s.aplod/manifest.json"));
  auto full = loadMesh(mesh);
  ASSERT_TRUE(full);
  const uint64_t held = estimateHeldMemory(full.value());
  struct Case {
    std::vector<std::string> flags;
    uint64_t limit;
    std::string message;
  };
  const std::vector<Case> cases = {
      {{}, held - 10 * kMiB, "s.ply: 110592 triangles need an estimated"},
      {{"--maps", "all", "--max-atlas", "2048"},
       held + 100 * kMiB,
       "s.ply: lod 1: its maps (normal_moments, color, color_normal, horizon, "},
      {{"--max-atlas", "2048"}, held + 30 * kMiB, "s.ply: lod 1: its maps (normal_moments, "},
  };
  for (const Case& c : cases) {
    std::vector<std::string> args = {"build", mesh, "-o", out, "--force", "--max-memory", std::to_string(c.limit)};
    args.insert(args.end(), c.flags.begin(), c.flags.end());
    const MeasuredRun run = measuredAplod(args, dir);
    EXPECT_EQ(run.code, 1) << c.message;
    EXPECT_THAT(run.err, HasSubstr(c.message));
    EXPECT_THAT(run.err, HasSubstr(c.flags.empty() ? "need an estimated" : " texels) need an estimated"));
    EXPECT_THAT(run.err, HasSubstr("over --max-memory " + memoryText(c.limit)));
    if (!kSanitized) {
      EXPECT_LT(run.peak_bytes, c.limit) << c.message;
    }
    EXPECT_EQ(test::readAll(dir.file("s.aplod/manifest.json")), before) << c.message;
  }
  // A fresh output: nothing is left behind.
  const MeasuredRun fresh =
      measuredAplod({"build", mesh, "-o", dir.file("new.aplod"), "--max-memory", std::to_string(held - kMiB)}, dir);
  EXPECT_EQ(fresh.code, 1);
  EXPECT_FALSE(std::filesystem::exists(dir.path() / "new.aplod"));
  for (const auto& entry : std::filesystem::directory_iterator(dir.path()))
    EXPECT_THAT(entry.path().filename().string(), ::testing::Not(HasSubstr("new.aplod")))
        << "a temporary folder was left";
  // The forms a size takes, and a wrong one.
  EXPECT_EQ(aplod("build s.ply -o s.aplod --force --max-atlas 256 --samples 1 --max-memory none", dir).code, 0);
  EXPECT_EQ(aplod("build s.ply -o s.aplod --force --max-atlas 256 --samples 1 --max-memory 90%", dir).code, 0);
  const CliRun wrong = aplod("build s.ply -o s.aplod --force --max-memory 2Q", dir);
  EXPECT_EQ(wrong.code, 2);
  EXPECT_THAT(wrong.err, HasSubstr("--max-memory: '2Q': unknown unit 'Q'"));
  const CliRun help = aplod("help build", dir);
  EXPECT_THAT(help.out, HasSubstr("--max-memory SIZE"));
  EXPECT_THAT(help.out, HasSubstr("(default 75%)"));
}

// The sweep's and the viewer's memory models (verify/sweep.h, viewer/view_state.h) against
// the peak resident set of real runs: frames dominated by the images, the strip and the
// converged columns, and a screenshot dominated by its framebuffer. Each estimate must
// bound the peak (so that a run under --max-memory stays under it) within 1.5x (the room
// kept in the models' figures). A 100000 px sweep at --max-res 5000 held 3.3 GB unguarded:
// over a limit it is refused before it renders or writes anything.
TEST(Cli, SweepAndViewMemoryEstimatesBoundTheirPeaks) {
  if (kSanitized) GTEST_SKIP() << "peak memory is not comparable under AddressSanitizer";
  test::TempDir dir;
  ASSERT_EQ(aplod("build '" + (test::dataDir() / "spot/spot_triangulated.obj").string() + "' -o s.aplod", dir).code, 0);
  auto asset = readAsset(dir.file("s.aplod"));
  ASSERT_TRUE(asset) << asset.error().message;
  auto check = [&](const std::string& what, const MeasuredRun& run, uint64_t estimate) {
    ASSERT_EQ(run.code, 0) << what << ": " << run.err;
    const std::string figures =
        what + ": estimated " + memoryText(estimate) + ", measured " + memoryText(run.peak_bytes);
    std::cout << figures << "\n";
    EXPECT_GE(estimate, run.peak_bytes) << figures;
    EXPECT_LE(double(estimate), 1.5 * double(run.peak_bytes)) << figures;
  };
  struct Sweep {
    int max_res, converged;
    bool images;
  };
  for (const Sweep& c : {Sweep{1024, 0, true}, Sweep{1024, 0, false}, Sweep{256, 8, false}}) {
    SweepOptions o;
    o.sizes = {100000}, o.views = {{30, 60}}, o.lights = {{60, 50}}, o.variants = {Variant::MomentsHorizon};
    o.spp = 1, o.floor_samples = 1, o.converged = c.converged, o.max_res = c.max_res, o.images = c.images;
    std::vector<std::string> args = {"sweep",           dir.file("s.aplod"),
                                     "--sizes",         "100000",
                                     "--view",          "30:60",
                                     "--light",         "60:50",
                                     "--variants",      "V5",
                                     "--spp",           "1",
                                     "--floor-samples", "1",
                                     "--converged",     std::to_string(c.converged),
                                     "--max-res",       std::to_string(c.max_res),
                                     "--out",           dir.file("sweep")};
    if (!c.images) args.push_back("--no-images");
    const std::string what = "sweep at --max-res " + std::to_string(c.max_res) + ", --converged " +
                             std::to_string(c.converged) + (c.images ? "" : ", --no-images");
    check(what, measuredAplod(args, dir), estimateSweepMemory(asset.value(), asset.value().meshes[0], o).total());
  }
  const int lod = selectLod(asset.value().manifest, 256);
  check(
      "view --screenshot 2048 x 2048",
      measuredAplod(
          {"view", dir.file("s.aplod"), "--width", "2048", "--height", "2048", "--screenshot", dir.file("v.png")}, dir),
      estimateViewMemory(asset.value(), {lod}, 2048, 2048));

  // Over the limit: refused with the figures, nothing rendered or written.
  const CliRun sweep = aplod("sweep s.aplod --sizes 100000 --max-res 8192 --max-memory 1G --out big", dir);
  EXPECT_EQ(sweep.code, 1) << sweep.err;
  EXPECT_THAT(sweep.err, HasSubstr("s.aplod: at 100000 px the sweep would need about "));
  EXPECT_THAT(sweep.err, HasSubstr("over --max-memory 1 GiB; a smaller --max-res"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("big")));
  const CliRun view =
      aplod("view s.aplod --width 8192 --height 8192 --max-memory 1G --screenshot big.png", dir, kNoLeakCheck);
  EXPECT_EQ(view.code, 1) << view.err;
  EXPECT_THAT(view.err, HasSubstr("the screenshot would need about "));
  EXPECT_THAT(view.err, HasSubstr("(8192 x 8192 pixels, LOD 0 uploaded), over --max-memory 1 GiB"));
  EXPECT_FALSE(std::filesystem::exists(dir.file("big.png")));
}

}  // namespace
}  // namespace aplod
