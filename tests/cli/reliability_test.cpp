// Reliability as a user meets it (the reliability issue's cases): writes that replace only
// regular files, reads that stay inside the asset and never block, a manifest and a
// --source that must fit the meshes, sweeps that measure something, and rebuilds that keep
// or refuse what is not theirs. Each test failed before its fix.
#include <fcntl.h>
#include <stdio.h>
#include <string.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <thread>
#include <tuple>

#include <gmock/gmock.h>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "tests/cli/cli_support.h"
#include "tests/test_support.h"
#include "util/file_io.h"
#include "util/image_io.h"
#include "util/sha256.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;
using ::testing::HasSubstr;

const std::string kNoLeakCheck = "ASAN_OPTIONS=detect_leaks=0 ";  // the GL driver's
const std::string kSpot = (test::dataDir() / "spot/spot_triangulated.obj").string();

// The Spot built with the defaults into DIR/s.aplod (0.4 s: one coarse level with maps).
void buildSpot(const test::TempDir& dir, const std::string& name = "s.aplod") {
  const CliRun r = aplod("build '" + kSpot + "' -o " + name, dir);
  ASSERT_EQ(r.code, 0) << r.err;
}

nlohmann::json readJson(const std::string& path) { return nlohmann::json::parse(test::readAll(path)); }

// A sweep.csv's rows as cells, its header line in `header`.
std::vector<std::vector<std::string>> csvRows(const std::string& path, std::string* header = nullptr) {
  std::istringstream lines(test::readAll(path));
  std::string line;
  std::getline(lines, line);
  if (header) *header = line;
  std::vector<std::vector<std::string>> rows;
  while (std::getline(lines, line)) {
    std::istringstream s(line);
    rows.emplace_back();
    for (std::string cell; std::getline(s, cell, ',');) rows.back().push_back(cell);
  }
  return rows;
}

void writeJson(const std::string& path, const nlohmann::json& j) { std::ofstream(path) << j.dump(2); }

// The run of `args` (absolute paths) that must end within `seconds`: its exit code, or -1
// if it had to be killed (it hung).
int runWithin(const std::vector<std::string>& args, double seconds, const std::string& stderr_path) {
  const pid_t pid = spawnAplod(args, stderr_path);
  if (pid == 0) return -2;
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > until) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -3;
}

// Renaming a temporary over a device, a FIFO or a symbolic link destroys it (as root,
// `--json /dev/null` replaced the system's /dev/null). Only a regular file or a missing
// path is ever replaced; the rest is refused by name and left as it was.
TEST(Reliability, WritesReplaceOnlyRegularFiles) {
  test::TempDir dir;
  ASSERT_EQ(::mkfifo(dir.file("out.fifo").c_str(), 0644), 0);
  dir.write("target.json", "keep");
  fs::create_symlink("target.json", dir.file("link.json"));
  fs::create_directory(dir.file("folder.ply"));
  struct Case {
    std::string args, destination;
    fs::file_type type;
    std::string says;
  };
  const std::vector<Case> cases = {
      {"info '" + kSpot + "' --json out.fifo", "out.fifo", fs::file_type::fifo, "is a FIFO"},
      {"info '" + kSpot + "' --json link.json", "link.json", fs::file_type::symlink, "is a symbolic link"},
      {"gen plane --resolution 16 -o out.fifo", "out.fifo", fs::file_type::fifo, "is a FIFO"},
      {"gen plane --resolution 16 -o link.json", "link.json", fs::file_type::symlink, "is a symbolic link"},
      {"gen plane --resolution 16 -o folder.ply", "folder.ply", fs::file_type::directory, "is a directory"},
  };
  for (const Case& c : cases) {
    const CliRun r = aplod(c.args, dir);
    EXPECT_EQ(r.code, 1) << c.args;
    EXPECT_THAT(r.err, HasSubstr(c.destination + ": " + c.says)) << c.args;
    EXPECT_EQ(fs::symlink_status(dir.file(c.destination)).type(), c.type) << c.args;
  }
  EXPECT_EQ(test::readAll(dir.file("target.json")), "keep");
  // No temporary is left behind either.
  for (const auto& entry : fs::directory_iterator(dir.path()))
    EXPECT_THAT(entry.path().filename().string(), ::testing::Not(::testing::StartsWith(".tmp-")));
  // The device itself, checked without writing to it.
  const Result<void> device = checkReplaceable("/dev/null");
  ASSERT_FALSE(device);
  EXPECT_THAT(device.error().message, HasSubstr("/dev/null: is a device"));
  EXPECT_TRUE(checkReplaceable(dir.file("target.json")));
  EXPECT_TRUE(checkReplaceable(dir.file("missing.json")));
}

// A map file that is a FIFO hung the sweep forever (a character device such as
// /dev/urandom: at 100% CPU); it is refused as not a regular file.
TEST(Reliability, AMapThatIsAFifoIsRefusedNotReadForever) {
  test::TempDir dir;
  buildSpot(dir);
  const std::string map = dir.file("s.aplod/lod_1_normal_moments.exr");
  ASSERT_TRUE(fs::remove(map));
  ASSERT_EQ(::mkfifo(map.c_str(), 0644), 0);
  const int code = runWithin({"sweep", dir.file("s.aplod"), "--out", dir.file("sweep"), "--sizes", "16", "--variants",
                              "V5", "--no-images", "--converged", "0", "--floor-samples", "1"},
                             60, dir.file("err.txt"));
  EXPECT_EQ(code, 1) << "-1: killed after a minute";
  EXPECT_THAT(test::readAll(dir.file("err.txt")), HasSubstr("lod_1_normal_moments.exr: not a regular file"));
}

// A file name Linux allows but JSON cannot hold (Latin-1) failed the build at its end
// ("internal error: invalid UTF-8 byte"); the manifest records it with the byte escaped.
TEST(Reliability, AFileNameThatIsNotUtf8Builds) {
  test::TempDir dir;
  const std::string name =
      "sp\xff"
      "ot.obj";
  fs::copy_file(kSpot, dir.file(name));
  const CliRun r = aplod("build '" + name + "' -o s.aplod", dir);
  ASSERT_EQ(r.code, 0) << r.err;
  const nlohmann::json manifest = readJson(dir.file("s.aplod/manifest.json"));
  EXPECT_THAT(manifest["source"]["path"].get<std::string>(), HasSubstr("sp\\xFFot.obj"));
  EXPECT_EQ(aplod("info s.aplod", dir).code, 0);
}

// A manifest whose bounding sphere does not fit its meshes aborted the sweep inside Embree
// (a radius of 1e20 puts the camera beyond Embree's range: exit 134), and a radius of 0
// framed nothing; both are errors naming the manifest.
TEST(Reliability, ABoundingSphereThatDoesNotFitTheMeshIsRefused) {
  test::TempDir dir;
  buildSpot(dir);
  const nlohmann::json good = readJson(dir.file("s.aplod/manifest.json"));
  for (double radius : {1e20, 0.0, -1.0, 2 * good["bounding_sphere"]["radius"].get<double>()}) {
    nlohmann::json bad = good;
    bad["bounding_sphere"]["radius"] = radius;
    writeJson(dir.file("s.aplod/manifest.json"), bad);
    const CliRun r = aplod("sweep s.aplod --sizes 16 --variants V5 --no-images --converged 0 --floor-samples 1", dir);
    EXPECT_EQ(r.code, 1) << radius << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("s.aplod/manifest.json: ")) << radius;
  }
}

// A --source at another scale than the asset's rendered references of something else (at
// 1e17, Embree aborted); its bounds must match the asset's.
TEST(Reliability, ASourceThatDoesNotMatchTheAssetIsRefused) {
  test::TempDir dir;
  buildSpot(dir);
  std::ifstream in(kSpot);
  std::ofstream out(dir.file("big.obj"));
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("v ", 0) == 0) {
      std::istringstream s(line.substr(2));
      double x, y, z;
      s >> x >> y >> z;
      out << "v " << x * 1e17 << ' ' << y * 1e17 << ' ' << z * 1e17 << '\n';
    } else if (line.rfind("f ", 0) == 0) {  // positions only: the texture coordinates are not copied
      std::istringstream s(line.substr(2));
      out << 'f';
      for (std::string corner; s >> corner;) out << ' ' << corner.substr(0, corner.find('/'));
      out << '\n';
    }
  }
  out.close();
  const CliRun r = aplod("sweep s.aplod --source big.obj --sizes 16 --variants V5 --no-images --converged 0", dir);
  EXPECT_EQ(r.code, 1) << r.err;
  EXPECT_THAT(r.err, HasSubstr("big.obj: its bounds"));
}

// A frame with no interior pixel reported an interior error of 0 and below_noise_floor=1:
// a pass. Such rows say no_pixels=1, are never below the floor, and the sweep warns.
TEST(Reliability, AFrameWithoutPixelsIsNoPass) {
  test::TempDir dir;
  buildSpot(dir);
  const CliRun some = aplod(
      "sweep s.aplod --sizes 1,32 --out b --variants V5 --no-images --converged 0 --floor-samples 1 --view 30:60 "
      "--light 60:50",
      dir);
  ASSERT_EQ(some.code, 0) << some.err;
  std::string header;
  const auto rows = csvRows(dir.file("b/sweep.csv"), &header);
  EXPECT_THAT(header, ::testing::EndsWith(",few_pixels,no_pixels"));
  int empty = 0, measured = 0;
  for (const std::vector<std::string>& cells : rows) {
    ASSERT_EQ(cells.size(), 30u);
    const bool no_pixels = cells[29] == "1";
    (no_pixels ? empty : measured) += 1;
    EXPECT_EQ(no_pixels, cells[9] == "0");  // interior_pixels
    if (no_pixels) {
      EXPECT_EQ(cells[21], "0");  // below_noise_floor
    }
  }
  EXPECT_EQ(empty, 1);
  EXPECT_EQ(measured, 1);
  EXPECT_THAT(some.out + some.err, HasSubstr("1 of 2 rows have no interior pixel"));
}

// --force deleted everything in the folder besides the asset (a sweep written into it), and
// --stage bake did so without --force. Now --force refuses such a folder unless
// --force-delete-extra, and the stages that rewrite an asset in place keep what is not theirs.
TEST(Reliability, RebuildsDeleteOnlyWhatTheyWrote) {
  test::TempDir dir;
  buildSpot(dir);
  fs::create_directory(dir.file("s.aplod/sweep"));
  dir.write("s.aplod/sweep/sweep.csv", "mine");
  dir.write("s.aplod/notes.txt", "mine too");
  const CliRun refused = aplod("build '" + kSpot + "' -o s.aplod --force", dir);
  EXPECT_EQ(refused.code, 1);
  EXPECT_THAT(refused.err, HasSubstr("holds 2 entries that are not part of the asset (notes.txt, sweep)"));
  EXPECT_EQ(test::readAll(dir.file("s.aplod/notes.txt")), "mine too");
  for (const char* stage : {"bake", "atlas"}) {
    const CliRun r = aplod(std::string("build -o s.aplod --stage ") + stage, dir);
    ASSERT_EQ(r.code, 0) << stage << ": " << r.err;
    EXPECT_EQ(test::readAll(dir.file("s.aplod/notes.txt")), "mine too") << stage;
    EXPECT_EQ(test::readAll(dir.file("s.aplod/sweep/sweep.csv")), "mine") << stage;
  }
  const CliRun deleted = aplod("build '" + kSpot + "' -o s.aplod --force-delete-extra", dir);
  ASSERT_EQ(deleted.code, 0) << deleted.err;
  EXPECT_FALSE(fs::exists(dir.file("s.aplod/notes.txt")));
  EXPECT_FALSE(fs::exists(dir.file("s.aplod/sweep")));
  // A folder whose manifest only says {"format": "aplod"} is not an asset to replace.
  fs::create_directory(dir.file("fake.aplod"));
  dir.write("fake.aplod/manifest.json", R"({"format": "aplod"})");
  dir.write("fake.aplod/thesis.tex", "years of work");
  const CliRun fake = aplod("build '" + kSpot + "' -o fake.aplod --force-delete-extra", dir);
  EXPECT_EQ(fake.code, 1);
  EXPECT_THAT(fake.err, HasSubstr("fake.aplod: exists but its manifest does not pass the asset check"));
  EXPECT_EQ(test::readAll(dir.file("fake.aplod/thesis.tex")), "years of work");
}

// Readers followed a mesh's "comment TextureFile ../../x" and symbolic links out of the
// asset folder; every file of an asset is a plain name there and a regular file.
TEST(Reliability, AssetReadsStayInsideTheFolder) {
  test::TempDir dir;
  buildSpot(dir);
  // Without the manifest's record of its files (an asset from before it, or a manifest
  // edited to match), which would refuse any changed file first.
  nlohmann::json manifest = readJson(dir.file("s.aplod/manifest.json"));
  manifest.erase("files");
  writeJson(dir.file("s.aplod/manifest.json"), manifest);
  fs::copy(dir.file("s.aplod"), dir.file("t.aplod"), fs::copy_options::recursive);
  // A texture outside, named by the full mesh.
  {
    const std::string ply = dir.file("s.aplod/lod_0.ply");
    std::string bytes = test::readAll(ply);
    const std::string comment = "comment written by aplod\n";
    ASSERT_NE(bytes.find(comment), std::string::npos);
    bytes.replace(bytes.find(comment), comment.size(), "comment TextureFile ../outside.png\n");
    std::ofstream(ply, std::ios::binary) << bytes;
    fs::copy_file((test::dataDir() / "spot/spot_texture.png"), dir.file("outside.png"));
    const CliRun r = aplod("info s.aplod", dir);
    EXPECT_EQ(r.code, 1);
    EXPECT_THAT(r.err, HasSubstr("'../outside.png'"));
  }
  // A map that is a symbolic link to a file outside.
  {
    const std::string map = dir.file("t.aplod/lod_1_normal_moments.exr");
    fs::rename(map, dir.file("outside.exr"));
    fs::create_symlink("../outside.exr", map);
    const CliRun r = aplod("sweep t.aplod --sizes 16 --variants V5 --no-images --converged 0", dir);
    EXPECT_EQ(r.code, 1);
    EXPECT_THAT(r.err, HasSubstr("lod_1_normal_moments.exr: is a symbolic link"));
  }
}

// Readers opened each file of an asset by its path, so a rebuild exchanging the asset in the
// middle of a read mixed the old manifest with new files (two assets swapped every 50 ms:
// info failed 12 of 40 runs, view 11 of 25, e.g. "lod_1.ply: has 2559 triangles, the
// manifest says 768"). Now every read is of one folder, opened once: while two assets are
// exchanged under one name every 50 ms (as --force does), info, sweep and view each give a
// whole old or a whole new result, never a mix, and never an error.
TEST(Reliability, ReadsDuringAnExchangeSeeOneAssetWhole) {
  test::TempDir dir;
  buildSpot(dir, "cur.aplod");
  ASSERT_EQ(aplod("build '" + kSpot + "' -o alt.aplod --pixel-error 1 --min-triangles 100", dir).code, 0);
  auto levels = [&](const std::string& asset) {
    std::vector<size_t> t;
    const nlohmann::json manifest = readJson(dir.file(asset + "/manifest.json"));
    for (const auto& l : manifest["lods"]) t.push_back(l["triangles"]);
    return t;
  };
  const std::vector<size_t> a = levels("cur.aplod"), b = levels("alt.aplod");
  ASSERT_NE(a, b);
  std::atomic<bool> stop{false};
  std::atomic<int> swaps{0};
  std::thread swapper([&] {
    while (!stop) {
      ASSERT_EQ(::renameat2(AT_FDCWD, dir.file("cur.aplod").c_str(), AT_FDCWD, dir.file("alt.aplod").c_str(),
                            RENAME_EXCHANGE),
                0);
      ++swaps;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
  });
  int infos = 0, sweeps = 0, views = 0;
  for (int run = 0; run < 16; ++run) {
    const CliRun info = aplod("info cur.aplod --json info.json", dir);
    ASSERT_EQ(info.code, 0) << info.err;
    std::vector<size_t> seen;
    const nlohmann::json described = readJson(dir.file("info.json"));
    for (const auto& l : described["lods"]) seen.push_back(l["triangles"]);
    EXPECT_TRUE(seen == a || seen == b) << info.out;
    ++infos;
    if (run % 2 == 0) {
      const CliRun sweep = aplod(
          "sweep cur.aplod --out sw --sizes 64,16 --variants V5 --no-images --converged 0 --floor-samples 1 "
          "--view 30:60 --light 60:50 --max-res 64",
          dir);
      ASSERT_EQ(sweep.code, 0) << sweep.err;
      // Each row's LOD and triangles from one asset, all rows from the same.
      int of_a = 0, of_b = 0, rows = 0;
      for (const std::vector<std::string>& cells : csvRows(dir.file("sw/sweep.csv"))) {
        const size_t lod = std::stoul(cells[6]), triangles = std::stoul(cells[7]);
        of_a += lod < a.size() && a[lod] == triangles;
        of_b += lod < b.size() && b[lod] == triangles;
        ++rows;
      }
      EXPECT_TRUE(of_a == rows || of_b == rows) << of_a << " / " << of_b << " of " << rows;
      ++sweeps;
    }
    if (run % 4 == 0) {
      const CliRun view =
          aplod("view cur.aplod --size 40 --width 64 --height 48 --screenshot v.png", dir, kNoLeakCheck);
      EXPECT_EQ(view.code, 0) << view.err;
      ++views;
    }
  }
  stop = true;
  swapper.join();
  EXPECT_GT(swaps, 40);  // the reads ran through many exchanges
  EXPECT_EQ(infos + sweeps + views, 16 + 8 + 4);
}

// A file changed after the build (a byte of a map, same size) was read without a word; the
// manifest's record of each file's size and SHA-256 makes it an error naming the file.
TEST(Reliability, AChangedFileIsAnErrorNamingIt) {
  test::TempDir dir;
  buildSpot(dir);
  const nlohmann::json manifest = readJson(dir.file("s.aplod/manifest.json"));
  ASSERT_TRUE(manifest.contains("files"));
  EXPECT_EQ(manifest["files"].size(), 3u);  // lod_0.ply, lod_1.ply, lod_1_normal_moments.exr
  const std::string map = dir.file("s.aplod/lod_1_normal_moments.exr");
  std::string bytes = test::readAll(map);
  bytes[bytes.size() / 2] ^= 1;
  std::ofstream(map, std::ios::binary) << bytes;
  const CliRun r = aplod("sweep s.aplod --sizes 16 --variants V5 --no-images --converged 0", dir);
  EXPECT_EQ(r.code, 1);
  EXPECT_THAT(r.err, HasSubstr("lod_1_normal_moments.exr: does not match the manifest's SHA-256"));
  // An asset written before the record reads as before.
  nlohmann::json old = manifest;
  old.erase("files");
  writeJson(dir.file("s.aplod/manifest.json"), old);
  EXPECT_EQ(aplod("info s.aplod", dir).code, 0);
}

// Sweep, view, info and export each checked parts of the manifest (a centre of two numbers,
// unsorted levels, an atlas side of 0 and a roughness of 0 passed; view took a map of the
// wrong size that sweep refused). One validator now refuses each, the same in every reader.
TEST(Reliability, EveryReaderRefusesTheSameBadManifests) {
  test::TempDir dir;
  const CliRun built = aplod("build '" + kSpot + "' -o s.aplod --levels 2 --min-triangles 100", dir);  // 0.6 s
  ASSERT_EQ(built.code, 0) << built.err;
  const std::string manifest_path = dir.file("s.aplod/manifest.json");
  const nlohmann::json good = readJson(manifest_path);
  ASSERT_EQ(good["lods"].size(), 3u);
  ASSERT_FALSE(good["lods"][1]["maps"].empty());
  // A few of the cases of Asset.TheValidatorRefusesWhatNoBuildWrites, through every reader.
  using Edit = std::function<void(nlohmann::json&)>;
  const std::vector<std::tuple<std::string, Edit, std::string>> cases = {
      {"a centre of two numbers",
       [](nlohmann::json& j) {
         j["bounding_sphere"]["center"] = {0, 0};
       },
       "bounding_sphere.center needs three numbers"},
      {"the levels out of order",
       [](nlohmann::json& j) {
         std::swap(j["lods"][1], j["lods"][2]);
         j["lods"][1]["index"] = 1, j["lods"][2]["index"] = 2;
       },
       "lods[2].triangles ("},
      {"an atlas 0 wide", [](nlohmann::json& j) { j["lods"][1]["atlas"]["width"] = 0; },
       "lods[1].atlas.width (0) must be a multiple of 4"},
      {"a roughness of 0", [](nlohmann::json& j) { j["material"]["roughness"] = 0; },
       "material.roughness (0) is not in [0.01, 1]"},
  };
  const std::vector<std::string> readers = {
      "info s.aplod",
      "sweep s.aplod --sizes 40 --variants V5 --no-images --converged 0 --floor-samples 1",  // LOD 1's size
      "view s.aplod --size 40 --width 64 --height 48 --screenshot v.png", "export s.aplod -o s.glb"};
  auto read = [&](const std::string& reader) { return aplod(reader, dir, kNoLeakCheck); };  // view's GL driver
  for (const auto& [what, edit, message] : cases) {
    nlohmann::json bad = good;
    edit(bad);
    writeJson(manifest_path, bad);
    for (const std::string& reader : readers) {
      const CliRun r = read(reader);
      EXPECT_EQ(r.code, 1) << what << ", " << reader << ": " << r.out << r.err;
      EXPECT_THAT(r.err, HasSubstr("s.aplod/manifest.json: " + message)) << what << ", " << reader;
    }
  }
  EXPECT_FALSE(fs::exists(dir.file("v.png")));
  EXPECT_FALSE(fs::exists(dir.file("s.glb")));
  EXPECT_FALSE(fs::exists(dir.file("aplod-sweep")));  // a failed sweep left images/ and reference-cache/
  // A map file of another level's size, recorded as the asset's own: the readers of maps
  // refuse it by name (view drew it).
  nlohmann::json swapped = good;
  const std::string map1 = dir.file("s.aplod/lod_1_normal_moments.exr");
  fs::copy_file(map1, dir.file("kept.exr"));
  fs::copy_file(dir.file("s.aplod/lod_2_normal_moments.exr"), map1, fs::copy_options::overwrite_existing);
  const std::string bytes = test::readAll(map1);
  swapped["files"]["lod_1_normal_moments.exr"] = {{"bytes", bytes.size()}, {"sha256", sha256Hex(bytes)}};
  writeJson(manifest_path, swapped);
  for (size_t k = 1; k < readers.size(); ++k) {  // info reads no map
    const CliRun r = read(readers[k]);
    EXPECT_EQ(r.code, 1) << readers[k] << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("lod_1_normal_moments.exr: ")) << readers[k];
    EXPECT_THAT(r.err, HasSubstr(" texels, the manifest's atlas is ")) << readers[k] << ": " << r.err;
  }
  // The asset as built passes every reader (the refusals above are the edits').
  writeJson(manifest_path, good);
  fs::copy_file(dir.file("kept.exr"), map1, fs::copy_options::overwrite_existing);
  for (const std::string& reader : readers) {
    const CliRun r = read(reader);
    EXPECT_EQ(r.code, 0) << reader << ": " << r.err;
  }
}

// Names in `dir` that hold ".tmp-" (a write's temporaries: files and asset folders).
std::vector<std::string> temporariesIn(const test::TempDir& dir) {
  std::vector<std::string> names;
  for (const auto& entry : fs::directory_iterator(dir.path()))
    if (entry.path().filename().string().find(".tmp-") != std::string::npos)
      names.push_back(entry.path().filename().string());
  return names;
}

// Standard output on a full disk exited 0 with nothing written; names of 245 to 255 bytes
// (the filesystem's limit) failed, since their temporaries' names were longer than that.
TEST(Reliability, OutputThatCannotBeWrittenFailsAndLongNamesAreWritten) {
  test::TempDir dir;
  buildSpot(dir);
  const std::string err = dir.file("full.err");
  const int status = std::system(
      ("cd '" + dir.path().string() + "' && '" + APLOD_BINARY + "' info s.aplod >/dev/full 2>'" + err + "'").c_str());
  EXPECT_EQ(WIFEXITED(status) ? WEXITSTATUS(status) : -1, 1);
  EXPECT_THAT(test::readAll(err), HasSubstr("aplod: cannot write to standard output: No space left on device"));
  const std::string long_name(250, 'a');  // with ".ply" or ".json": 254 or 255 bytes
  const CliRun gen = aplod("gen plane --resolution 16 -o " + long_name + ".ply", dir);
  EXPECT_EQ(gen.code, 0) << gen.err;
  EXPECT_TRUE(fs::is_regular_file(dir.file(long_name + ".ply")));
  const std::string asset = long_name.substr(0, 245) + ".aplod";  // 251 bytes
  for (const char* force : {"", " --force"}) {
    const CliRun build = aplod("build '" + kSpot + "' -o " + asset + force, dir);
    EXPECT_EQ(build.code, 0) << force << ": " << build.err;
  }
  const CliRun info = aplod("info " + asset + " --json " + long_name + ".json", dir);
  EXPECT_EQ(info.code, 0) << info.err;
  EXPECT_TRUE(fs::is_regular_file(dir.file(long_name + ".json")));
  EXPECT_THAT(temporariesIn(dir), ::testing::IsEmpty());
}

// A build stopped by SIGTERM or SIGINT (a scheduler's time limit, Ctrl-C) left its
// temporary folder behind; now the signal removes it, and the run still ends as killed by
// that signal (for the shell and the scheduler to see).
TEST(Reliability, ASignalLeavesNoTemporary) {
  test::TempDir dir;
  ASSERT_EQ(aplod("gen terrain --resolution 256 -o t.ply", dir).code, 0);
  int interrupted = 0;
  for (int signal : {SIGTERM, SIGINT}) {
    const pid_t pid = spawnAplod({"build", dir.file("t.ply"), "-o", dir.file("t.aplod"), "--threads", "1"});
    ASSERT_GT(pid, 0);
    // Until the build has its temporary folder (it simplifies for a few seconds after).
    const auto until = std::chrono::steady_clock::now() + std::chrono::seconds(60);
    while (temporariesIn(dir).empty() && std::chrono::steady_clock::now() < until)
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    ASSERT_FALSE(temporariesIn(dir).empty()) << "no temporary appeared";
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    ASSERT_EQ(::kill(pid, signal), 0);
    int status = 0;
    ASSERT_EQ(::waitpid(pid, &status, 0), pid);
    if (WIFEXITED(status) && WEXITSTATUS(status) == 0) continue;  // it finished first: nothing to see
    ++interrupted;
    EXPECT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == signal) << status;
    EXPECT_EQ(temporariesIn(dir), std::vector<std::string>{}) << strsignal(signal);
    EXPECT_FALSE(fs::exists(dir.file("t.aplod")));
  }
  EXPECT_GE(interrupted, 1) << "both builds finished before their signal: the test saw nothing";
}

// A killed run's temporaries were removed only by a later build of the same asset; now any
// command that writes into a folder removes those there whose process is gone (and no one
// else's).
TEST(Reliability, StaleTemporariesOfAnyCommandAreRemoved) {
  test::TempDir dir;
  const pid_t child = spawnAplod({"--version"});
  ASSERT_GT(child, 0);
  ASSERT_EQ(::waitpid(child, nullptr, 0), child);  // a pid whose process is gone
  const std::string dead = std::to_string(child), alive = std::to_string(::getpid());
  struct Case {
    std::string command;
    std::vector<std::string> stale;
  };
  const std::vector<Case> cases = {
      {"info '" + kSpot + "' --json out.json", {".tmp-" + dead + "-0-out.json", ".tmp-" + dead + "-3-other.ply"}},
      {"gen plane --resolution 16 -o g.ply", {".tmp-" + dead + "-1-g.ply"}},
      {"build '" + kSpot + "' -o s.aplod", {"s.aplod.tmp-" + dead + "-0"}},
  };
  dir.write(".tmp-" + alive + "-0-live.json", "a live process's");
  for (const Case& c : cases) {
    for (const std::string& name : c.stale)
      if (name.find(".aplod") != std::string::npos) {
        fs::create_directory(dir.file(name));
        dir.write(name + "/lod_0.ply", "half");
      } else {
        dir.write(name, "half-written");
      }
    const CliRun r = aplod(c.command, dir);
    ASSERT_EQ(r.code, 0) << c.command << ": " << r.err;
    for (const std::string& name : c.stale) EXPECT_FALSE(fs::exists(dir.file(name))) << c.command << ": " << name;
    EXPECT_TRUE(fs::exists(dir.file(".tmp-" + alive + "-0-live.json"))) << c.command;
  }
}

// A texture small on disk but huge decoded (a one-colour 4096 x 4096 PNG: 50 KB, 400 MB as
// the floats it is decoded to) was decoded before --max-memory was asked (a 16384 x 16384
// one took a build to 6.4 GB under --max-memory 2G); now it is refused from its header.
TEST(Reliability, ATextureIsCountedAgainstMaxMemoryBeforeItIsDecoded) {
  test::TempDir dir;
  const int side = 4096;
  auto png = encodePng(side, side, 3, std::vector<unsigned char>(size_t(side) * side * 3, 128));
  ASSERT_TRUE(png);
  dir.write("big.png", png.value());
  ASSERT_LT(png.value().size(), 1u << 20);
  for (const std::string& command :
       {"build '" + kSpot + "' --texture big.png -o t.aplod", "info '" + kSpot + "' --texture big.png"}) {
    const CliRun r = aplod(command + " --max-memory 200M", dir);
    EXPECT_EQ(r.code, 1) << command << ": " << r.err;
    EXPECT_THAT(r.err, HasSubstr("big.png: decoding this 4096x4096 texture needs about")) << command;
    EXPECT_THAT(r.err, HasSubstr("over --max-memory 200 MiB")) << command;
  }
  EXPECT_FALSE(fs::exists(dir.file("t.aplod")));
  EXPECT_EQ(aplod("info '" + kSpot + "' --texture big.png --max-memory 1G", dir).code, 0);  // it fits there
}

// The triangle counts of the asset's levels as its manifest lists them.
std::vector<size_t> levelTriangles(const std::string& manifest_path) {
  std::vector<size_t> t;
  const nlohmann::json manifest = readJson(manifest_path);
  for (const auto& l : manifest["lods"]) t.push_back(l["triangles"]);
  return t;
}

// Every write of a build failing in turn (an LD_PRELOAD shim makes the N-th write, fsync
// or rename of a file fail with ENOSPC or EIO): the build fails with one line naming a
// file, and the destination is the old asset, whole (every file matches the manifest's
// record), or absent where there was none; nothing temporary is left. (Before, OpenEXR's
// writer waited forever on a failed write of its own: maps are now encoded in memory.)
TEST(Reliability, AWriteThatFailsAnywhereLeavesTheOldAssetOrNone) {
  test::TempDir dir;
  buildSpot(dir, "old.aplod");
  const std::vector<size_t> old_levels = levelTriangles(dir.file("old.aplod/manifest.json"));
  // A small build with maps (0.4 s a run): another mesh than the old asset's.
  const std::string build =
      "build '" + (test::dataDir() / "cgal/eight.off").string() + "' --min-triangles 100 --threads 1 ";
  const std::string shim = "LD_PRELOAD='" + std::string(APLOD_FAIL_WRITES) + "' ";
  const CliRun counted = aplod(build + "-o counted.aplod", dir, shim + "APLOD_WRITE_COUNT=count.txt ");
  ASSERT_EQ(counted.code, 0) << counted.err;
  const long total = std::stol(test::readAll(dir.file("count.txt")));
  ASSERT_GT(total, 10);  // each file's write, sync and rename, and the folder's
  const std::vector<size_t> new_levels = levelTriangles(dir.file("counted.aplod/manifest.json"));
  ASSERT_NE(new_levels, old_levels);
  int replaced = 0;
  for (long n = 1; n <= total; ++n) {
    // Odd points over the old asset (--force), even ones into a new folder.
    const bool replace = n % 2 == 1;
    const std::string errno_name = n % 4 < 2 ? "ENOSPC" : "EIO", target = replace ? "old.aplod" : "fresh.aplod";
    SCOPED_TRACE("write " + std::to_string(n) + " of " + std::to_string(total) + " (" + errno_name + "), " + target);
    const CliRun r = aplod(build + "-o " + target + (replace ? " --force" : ""), dir,
                           shim + "APLOD_FAIL_WRITE=" + std::to_string(n) + " APLOD_FAIL_ERRNO=" + errno_name + " ");
    if (r.code == 0) {
      // Only the exchange of old and new may fail without failing the build: it falls back
      // to two renames. The new asset is then whole.
      EXPECT_TRUE(replace) << "a failed write went unnoticed";
      EXPECT_EQ(aplod("info " + target, dir).code, 0);
      EXPECT_EQ(levelTriangles(dir.file(target + "/manifest.json")), new_levels);
      ++replaced;
      ASSERT_EQ(aplod("build '" + kSpot + "' -o old.aplod --force", dir).code, 0);
    } else {
      EXPECT_EQ(r.code, 1) << r.err;
      EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
      if (replace) {
        EXPECT_EQ(levelTriangles(dir.file("old.aplod/manifest.json")), old_levels);
        const CliRun info = aplod("info old.aplod", dir);  // every file checked against the record
        EXPECT_EQ(info.code, 0) << info.err;
      } else {
        EXPECT_FALSE(fs::exists(dir.file(target)));
      }
    }
    EXPECT_EQ(temporariesIn(dir), std::vector<std::string>{});
  }
  EXPECT_LE(replaced, 1);
}

}  // namespace
}  // namespace aplod
