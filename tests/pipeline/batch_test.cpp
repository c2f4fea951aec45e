// aplod batch: reading lists, the local pool (failed rows, skipping what is up to date, the
// memory bound) and the report, through the aplod binary as a user runs it.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>

#include <nlohmann/json.hpp>

#include "pipeline/batch.h"
#include "tests/cli/cli_support.h"
#include "tests/pipeline/batch_support.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::TempDir;

TEST(BatchList, TextListWithCommentsAndRelativePaths) {
  TempDir dir;
  fs::create_directories(dir.path() / "meshes");
  fs::copy_file(test::dataDir() / "cgal/eight.off", dir.path() / "meshes/eight.off");
  const std::string list = dir.write("list.txt",
                                     "# props\n"
                                     "meshes/eight.off   # relative to the list\n"
                                     "\n" +
                                         (test::dataDir() / "cgal/sphere.stl").string() + "\n");
  auto assets = readBatchList(list, {"--levels=2"}, nullptr);
  ASSERT_TRUE(assets) << assets.error().message;
  ASSERT_EQ(assets.value().size(), 2u);
  EXPECT_EQ(assets.value()[0].name, "eight");
  EXPECT_EQ(assets.value()[0].mesh, (dir.path() / "meshes/eight.off").string());
  EXPECT_EQ(assets.value()[1].name, "sphere");
  EXPECT_EQ(assets.value()[1].options, std::vector<std::string>{"--levels=2"});
}

TEST(BatchList, FolderTakesItsMeshFilesByName) {
  TempDir dir;
  for (const char* name : {"tetrahedron.off", "eight.off", "sphere.stl"})
    fs::copy_file(test::dataDir() / "cgal" / name, dir.path() / name);
  dir.write("notes.txt", "not a mesh");
  auto assets = readBatchList(dir.path().string(), {}, nullptr);
  ASSERT_TRUE(assets) << assets.error().message;
  std::vector<std::string> names;
  for (const BatchAsset& a : assets.value()) names.push_back(a.name);
  EXPECT_EQ(names, (std::vector<std::string>{"eight", "sphere", "tetrahedron"}));
}

TEST(BatchList, JsonGivesNamesAndOptionsOverTheBatchs) {
  TempDir dir;
  const std::string eight = (test::dataDir() / "cgal/eight.off").string();
  const json list = {
      {"options", {{"levels", 3}, {"lock-border", true}}},
      {"assets",
       {eight, {{"mesh", eight}, {"name", "eight-fine"}, {"options", {{"ratio", 0.5}, {"lock-border", false}}}}}}};
  auto assets = readBatchList(dir.write("list.json", list.dump()), {"--levels=2", "--maps=all"}, nullptr);
  ASSERT_TRUE(assets) << assets.error().message;
  ASSERT_EQ(assets.value().size(), 2u);
  // The list's options over the command line's, the asset's over the list's; sorted by name.
  EXPECT_EQ(assets.value()[0].options, (std::vector<std::string>{"--levels=3", "--lock-border", "--maps=all"}));
  EXPECT_EQ(assets.value()[1].name, "eight-fine");
  EXPECT_EQ(assets.value()[1].options, (std::vector<std::string>{"--levels=3", "--maps=all", "--ratio=0.5"}));
}

TEST(BatchList, ErrorsNameTheListAndTheEntry) {
  TempDir dir;
  const std::string eight = (test::dataDir() / "cgal/eight.off").string();
  auto missing = readBatchList(dir.write("a.txt", eight + "\nnowhere.ply\n"), {}, nullptr);
  ASSERT_FALSE(missing);
  EXPECT_NE(missing.error().message.find("a.txt"), std::string::npos) << missing.error().message;
  EXPECT_NE(missing.error().message.find("line 2"), std::string::npos) << missing.error().message;
  EXPECT_NE(missing.error().message.find("nowhere.ply"), std::string::npos) << missing.error().message;

  auto twice = readBatchList(dir.write("b.txt", eight + "\n" + eight + "\n"), {}, nullptr);
  ASSERT_FALSE(twice);
  EXPECT_NE(twice.error().message.find("a second asset named 'eight'"), std::string::npos) << twice.error().message;

  auto bad_key =
      readBatchList(dir.write("c.json", json{{"assets", {{{"mesh", eight}, {"levles", 2}}}}}.dump()), {}, nullptr);
  ASSERT_FALSE(bad_key);
  EXPECT_NE(bad_key.error().message.find("unknown key \"levles\""), std::string::npos) << bad_key.error().message;

  const BuildOptionCheck check = [](const std::vector<std::string>& o) -> std::optional<std::string> {
    for (const std::string& x : o)
      if (x.rfind("--levels=", 0) == 0) return std::nullopt;
    return std::string("no levels");
  };
  auto refused = readBatchList(dir.write("d.json", json{{"assets", {eight}}}.dump()), {}, check);
  ASSERT_FALSE(refused);
  EXPECT_NE(refused.error().message.find("assets[0] (eight): no levels"), std::string::npos) << refused.error().message;

  auto empty = readBatchList(dir.write("e.txt", "# nothing\n"), {}, nullptr);
  ASSERT_FALSE(empty);
  EXPECT_NE(empty.error().message.find("names no meshes"), std::string::npos) << empty.error().message;
}

TEST(BatchCli, AnOptionOutOfRangeInAJsonListIsRefusedBeforeAnyBuild) {
  TempDir dir;
  const json list = {
      {"assets", {{{"mesh", (test::dataDir() / "cgal/eight.off").string()}, {"options", {{"levels", 99}}}}}}};
  dir.write("list.json", list.dump());
  const CliRun run = aplod("batch list.json -o out", dir);
  EXPECT_EQ(run.code, 1) << run.err;
  EXPECT_NE(run.err.find("list.json: assets[0] (eight): --levels"), std::string::npos) << run.err;
  EXPECT_FALSE(fs::exists(dir.path() / "out" / "eight.aplod"));
}

// The local pool over three good meshes and a malformed one: one failed row, the rest built,
// and every later run redoing only what changed.
TEST(BatchLocal, FailedRowsSkipsAndRebuildsOnlyWhatChanged) {
  TempDir dir;
  const std::vector<std::string> good = {"eight.off", "mesh_with_border.off", "sphere.stl"};
  std::string list;
  for (const std::string& name : good) {
    fs::copy_file(test::dataDir() / "cgal" / name, dir.path() / name);
    list += name + "\n";
  }
  dir.write("bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n0 0\n");
  dir.write("list.txt", list + "bad.ply\n");
  const std::string options = " --levels 1 --hausdorff-samples 1000 --threads 1";

  const CliRun first = aplod("batch list.txt -o out --jobs 2" + options, dir);
  EXPECT_EQ(first.code, 1) << first.out << first.err;  // one failed
  std::map<std::string, BatchRow> rows = readBatchCsv(dir.file("out/batch.csv"));
  ASSERT_EQ(rows.size(), 4u);
  for (const char* name : {"eight", "mesh_with_border", "sphere"}) {
    const BatchRow& r = rows[name];
    EXPECT_EQ(r.status, "ok") << name << ": " << r.error;
    EXPECT_EQ(r.levels, 2) << name;
    EXPECT_GT(r.seconds, 0) << name;
    EXPECT_GT(r.peak_mib, 10) << name;
    EXPECT_GT(r.map_bytes, 0u) << name;
    EXPECT_TRUE(fs::is_regular_file(dir.path() / "out" / (std::string(name) + ".glb"))) << name;
    EXPECT_TRUE(fs::is_regular_file(dir.path() / "out/thumbs" / (std::string(name) + ".png"))) << name;
  }
  EXPECT_EQ(rows["bad"].status, "failed");
  EXPECT_NE(rows["bad"].error.find("bad.ply"), std::string::npos) << rows["bad"].error;
  EXPECT_NE(rows["bad"].error.find("lacks x, y or z"), std::string::npos) << rows["bad"].error;
  const std::string html = test::readAll(dir.file("out/index.html"));
  EXPECT_NE(html.find("thumbs/eight.png"), std::string::npos);
  EXPECT_NE(html.find("3 built, 0 up to date (skipped), 1 failed"), std::string::npos);

  // Nothing changed: every good asset is skipped.
  const CliRun second = aplod("batch list.txt -o out --jobs 2" + options, dir);
  EXPECT_EQ(second.code, 1) << second.err;
  rows = readBatchCsv(dir.file("out/batch.csv"));
  for (const char* name : {"eight", "mesh_with_border", "sphere"}) EXPECT_EQ(rows[name].status, "skipped") << name;
  EXPECT_EQ(rows["bad"].status, "failed");

  // A build that did not finish (its status left running, as a kill leaves it) is redone,
  // though its manifest matches.
  const std::string status_path = dir.file("out/status/sphere.json");
  json status = json::parse(test::readAll(status_path));
  status["state"] = "running";
  dir.write("out/status/sphere.json", status.dump());
  ASSERT_EQ(aplod("batch list.txt -o out --jobs 2" + options, dir).code, 1);
  rows = readBatchCsv(dir.file("out/batch.csv"));
  EXPECT_EQ(rows["sphere"].status, "ok");
  EXPECT_EQ(rows["eight"].status, "skipped");

  // A changed source rebuilds that asset alone; so does --rebuild all, and a changed option.
  fs::copy_file(test::dataDir() / "cgal/mushroom.off", dir.path() / "eight.off", fs::copy_options::overwrite_existing);
  const CliRun third = aplod("batch list.txt -o out" + options, dir);
  rows = readBatchCsv(dir.file("out/batch.csv"));
  EXPECT_EQ(rows["eight"].status, "ok");
  EXPECT_EQ(rows["mesh_with_border"].status, "skipped");
  EXPECT_EQ(rows["sphere"].status, "skipped");
  const CliRun fourth = aplod("batch list.txt -o out --ratio 0.5" + options, dir);
  rows = readBatchCsv(dir.file("out/batch.csv"));
  for (const char* name : {"eight", "mesh_with_border", "sphere"}) EXPECT_EQ(rows[name].status, "ok") << name;
  const CliRun fifth = aplod("batch list.txt -o out --ratio 0.5 --rebuild" + options, dir);
  rows = readBatchCsv(dir.file("out/batch.csv"));
  for (const char* name : {"eight", "mesh_with_border", "sphere"}) EXPECT_EQ(rows[name].status, "ok") << name;
}

// --max-memory bounds the running builds' estimates together: with room for one build,
// two jobs never overlap; without a bound they do.
TEST(BatchLocal, MaxMemoryKeepsBuildsFromOverlapping) {
  TempDir dir;
  for (const char* name : {"a", "b", "c"})
    fs::copy_file(test::dataDir() / "cgal/mushroom.off", dir.path() / (std::string(name) + ".off"));
  dir.write("list.txt", "a.off\nb.off\nc.off\n");
  const std::string options = " --jobs 3 --levels 1 --hausdorff-samples 1000 --threads 1";
  auto intervals = [&](const std::string& out) {
    std::vector<std::pair<double, double>> v;
    for (const char* name : {"a", "b", "c"}) {
      const json j = json::parse(test::readAll(dir.file(out + "/status/" + name + ".json")));
      v.emplace_back(j["started"].get<double>(), j["finished"].get<double>());
    }
    std::sort(v.begin(), v.end());
    return v;
  };
  // Each build's estimate is 160 MiB and more (the process alone): 250 MiB holds one.
  ASSERT_EQ(aplod("batch list.txt -o bounded --max-memory 250M" + options, dir).code, 0);
  const auto bounded = intervals("bounded");
  for (size_t i = 1; i < bounded.size(); ++i) EXPECT_LE(bounded[i - 1].second, bounded[i].first);
  ASSERT_EQ(aplod("batch list.txt -o free --max-memory none" + options, dir).code, 0);
  const auto free = intervals("free");
  EXPECT_LT(free[0].first + 0.0, free[1].second);  // the first two started together
  EXPECT_GT(free[0].second, free[1].first);
}

// Any file name is an asset name: the report's links are percent-encoded, its text escaped.
TEST(BatchLocal, NamesWithSpacesAndMarksAreLinkedWhole) {
  TempDir dir;
  fs::create_directories(dir.path() / "meshes");  // a folder list ('#' starts a comment in a text list)
  fs::copy_file(test::dataDir() / "cgal/eight.off", dir.path() / "meshes/my rock #1 & <co>.off");
  ASSERT_EQ(aplod("batch meshes -o out --levels 1 --hausdorff-samples 1000 --threads 1", dir).code, 0);
  EXPECT_TRUE(fs::is_regular_file(dir.path() / "out/my rock #1 & <co>.glb"));
  const std::string html = test::readAll(dir.file("out/index.html"));
  EXPECT_NE(html.find("src=\"thumbs/my%20rock%20%231%20%26%20%3Cco%3E.png\""), std::string::npos) << html;
  EXPECT_NE(html.find("<b>my rock #1 &amp; &lt;co&gt;</b>"), std::string::npos) << html;
  EXPECT_EQ(readBatchCsv(dir.file("out/batch.csv"))["my rock #1 & <co>"].status, "ok");
}

// One aplod batch at a time on a folder: a second, while the first builds, is refused and
// names the first's process.
TEST(BatchLocal, ASecondBatchOnTheSameFolderIsRefused) {
  TempDir dir;
  ASSERT_EQ(aplod("gen bumpy-sphere --resolution 120 -o slow.ply", dir).code, 0);
  dir.write("list.txt", "slow.ply\n");
  const pid_t first = spawnAplod({"batch", dir.file("list.txt"), "-o", dir.file("out"), "--threads", "1"});
  ASSERT_GT(first, 0);
  const bool running = [&] {
    for (int i = 0; i < 600; ++i, usleep(10000))
      if (test::readAll(dir.file("out/status/slow.json")).find("\"running\"") != std::string::npos) return true;
    return false;
  }();
  const CliRun second = aplod("batch list.txt -o out --threads 1", dir);
  int status = 0;
  waitpid(first, &status, 0);
  ASSERT_TRUE(running);
  EXPECT_EQ(second.code, 1);
  EXPECT_NE(second.err.find("another aplod batch is working on this folder (process " + std::to_string(first) + ")"),
            std::string::npos)
      << second.err;
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(readBatchCsv(dir.file("out/batch.csv"))["slow"].status, "ok");
}

// --sweep sweeps each built asset into NAME.sweep/, and the report links it.
TEST(BatchLocal, SweepIsLinkedFromTheReport) {
  TempDir dir;
  fs::copy_file(test::dataDir() / "cgal/eight.off", dir.path() / "eight.off");
  dir.write("list.txt", "eight.off\n");
  const CliRun run =
      aplod("batch list.txt -o out --sweep --sweep-sizes 16 --levels 1 --hausdorff-samples 1000 --threads 1", dir);
  ASSERT_EQ(run.code, 0) << run.out << run.err;
  EXPECT_TRUE(fs::is_regular_file(dir.path() / "out/eight.sweep/index.html"));
  EXPECT_TRUE(fs::is_regular_file(dir.path() / "out/eight.sweep/sweep.csv"));
  EXPECT_NE(test::readAll(dir.file("out/index.html")).find("href=\"eight.sweep/index.html\""), std::string::npos);
  EXPECT_EQ(readBatchCsv(dir.file("out/batch.csv"))["eight"].status, "ok");
}

// The Slurm scripts as --dry-run writes them (no Slurm needed): the array's size from
// --chunk, its throttle from --jobs, the CPUs from --threads, the memory from the builds'
// estimate or --task-memory, and the task's and the gather's commands.
TEST(BatchSlurmScripts, DryRunWritesTheArrayAndTheGather) {
  TempDir dir;
  std::string list;
  for (const char* name : {"a", "b", "c", "d", "e"}) {
    fs::copy_file(test::dataDir() / "cgal/eight.off", dir.path() / (std::string(name) + ".off"));
    list += std::string(name) + ".off\n";
  }
  dir.write("list.txt", list);
  const CliRun run = aplod(
      "batch list.txt -o out --scheduler slurm --dry-run --chunk 2 --jobs 2 --threads 3 "
      "--partition gpu --time 30:00 --levels 1",
      dir);
  ASSERT_EQ(run.code, 0) << run.err;
  EXPECT_NE(run.out.find("not submitted (--dry-run)"), std::string::npos) << run.out;
  const std::string array = test::readAll(dir.file("out/slurm/array.sbatch"));
  for (const char* line : {"#SBATCH --array=0-2%2\n", "#SBATCH --cpus-per-task=3\n", "#SBATCH --mem=256M\n",
                           "#SBATCH --kill-on-invalid-dep=yes\n", "#SBATCH --partition=gpu\n", "#SBATCH --time=30:00\n",
                           " batch --task \"$SLURM_ARRAY_TASK_ID\" '"})
    EXPECT_NE(array.find(line), std::string::npos) << line << " in\n" << array;
  const std::string gather = test::readAll(dir.file("out/slurm/gather.sbatch"));
  EXPECT_NE(gather.find(" batch --gather '" + fs::canonical(dir.path() / "out").string() + "'"), std::string::npos)
      << gather;
  const json plan = json::parse(test::readAll(dir.file("out/batch.json")));
  EXPECT_EQ(plan["build"].size(), 5u);
  EXPECT_EQ(plan["chunk"], 2);
  EXPECT_EQ(plan["array_job"], "");  // nothing submitted
  EXPECT_FALSE(fs::exists(dir.path() / "out/a.aplod"));
  // --task-memory sets the memory; a task past the plan's last is an error naming the plan.
  ASSERT_EQ(aplod("batch list.txt -o out --scheduler slurm --dry-run --task-memory 3G --levels 1", dir).code, 0);
  const std::string defaults = test::readAll(dir.file("out/slurm/array.sbatch"));
  EXPECT_NE(defaults.find("#SBATCH --mem=3072M\n"), std::string::npos) << defaults;
  // Without --jobs and --threads: every task at once, one CPU each.
  EXPECT_NE(defaults.find("#SBATCH --array=0-4%5\n"), std::string::npos) << defaults;
  EXPECT_NE(defaults.find("#SBATCH --cpus-per-task=1\n"), std::string::npos) << defaults;
  const CliRun late = aplod("batch --task 9 out", dir);
  EXPECT_EQ(late.code, 1);
  EXPECT_NE(late.err.find("batch.json: has no task 9 (5 tasks)"), std::string::npos) << late.err;
  // Options that go with Slurm alone are refused for the local pool.
  EXPECT_EQ(aplod("batch list.txt -o out --chunk 2", dir).code, 2);
}

}  // namespace
}  // namespace aplod
