// aplod batch --scheduler slurm against a real one-node Slurm cluster that the test starts
// and stops itself (tests/pipeline/slurm_cluster.sh): six meshes, one malformed and one
// whose task is cancelled mid-build. Skips where slurm-wlm and munge are not installed.
#include <gtest/gtest.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <thread>

#include <nlohmann/json.hpp>

#include "tests/cli/cli_support.h"
#include "tests/pipeline/batch_support.h"

namespace aplod {
namespace {

namespace fs = std::filesystem;
using json = nlohmann::json;
using test::TempDir;

// stdout of a shell command.
std::string shell(const std::string& command) {
  std::string out;
  if (FILE* p = ::popen(command.c_str(), "r")) {
    char buffer[4096];
    size_t n;
    while ((n = std::fread(buffer, 1, sizeof buffer, p)) > 0) out.append(buffer, n);
    ::pclose(p);
  }
  return out;
}

bool installed(const char* tool) {
  return std::system(("command -v " + std::string(tool) + " >/dev/null 2>&1").c_str()) == 0;
}

// Polls `done` every 0.1 s for up to `seconds`.
template <class Fn>
bool waitFor(double seconds, Fn&& done) {
  const auto until = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (std::chrono::steady_clock::now() < until) {
    if (done()) return true;
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
  }
  return done();
}

class BatchSlurm : public ::testing::Test {
 protected:
  void SetUp() override {
    for (const char* tool : {"sbatch", "scontrol", "scancel", "slurmctld", "slurmd", "munged"})
      if (!installed(tool))
        GTEST_SKIP() << tool << " is not installed: the Slurm test needs Debian's slurm-wlm and munge "
                     << "(scripts/setup.sh test installs them)";
    if (::geteuid() != 0) GTEST_SKIP() << "the test's own Slurm cluster needs root (slurmd runs jobs as their users)";
    cluster_ = dir_.file("cluster");
    const std::string start = script() + " start '" + cluster_ + "' 2>&1";
    const std::string out = shell(start + "; echo \"rc=$?\"");
    started_ = true;
    ASSERT_NE(out.find("rc=0"), std::string::npos) << "the test cluster did not start: " << out;
    ::setenv("SLURM_CONF", (cluster_ + "/slurm.conf").c_str(), 1);
  }
  void TearDown() override {
    // Every daemon the start began, by the PIDs it recorded, whatever the test did.
    if (started_) shell(script() + " stop '" + cluster_ + "' 2>&1");
    ::unsetenv("SLURM_CONF");
  }
  static std::string script() { return "'" + std::string(APLOD_SOURCE_DIR) + "/tests/pipeline/slurm_cluster.sh'"; }
  std::string jobField(const std::string& job, const std::string& key) {
    const std::string text = shell("scontrol show job -o " + job + " 2>/dev/null");
    const size_t at = text.find(" " + key + "=");
    if (at == std::string::npos) return "";
    const size_t from = at + key.size() + 2;
    return text.substr(from, text.find_first_of(" \n", from) - from);
  }
  bool jobDone(const std::string& job) {
    const std::string state = jobField(job, "JobState");
    return state == "COMPLETED" || state == "FAILED" || state == "CANCELLED" || state == "TIMEOUT";
  }

  TempDir dir_;
  std::string cluster_;
  bool started_ = false;
};

TEST_F(BatchSlurm, ArrayJobBuildsLikeLocalFailsTheBadAndTheKilledAndRerunsOnlyThem) {
  const std::vector<std::string> good = {"eight.off", "mesh_with_border.off", "sphere.stl", "mushroom.off"};
  for (const std::string& name : good) fs::copy_file(test::dataDir() / "cgal" / name, dir_.path() / name);
  dir_.write("bad.ply", "ply\nformat ascii 1.0\nelement vertex 3\nend_header\n0 0\n");
  // The one to cancel: about 5 s to build on one thread, long enough to be caught running.
  ASSERT_EQ(aplod("gen bumpy-sphere --resolution 160 -o slow.ply", dir_).code, 0);
  dir_.write("list.txt", "slow.ply\neight.off\nmesh_with_border.off\nbad.ply\nsphere.stl\nmushroom.off\n");
  const std::string options = " --levels 1 --hausdorff-samples 1000 --threads 1";

  // The same meshes built on this machine, without Slurm.
  for (const std::string& name : good) {
    const std::string stem = fs::path(name).stem().string();
    ASSERT_EQ(aplod("build " + name + " -o local/" + stem + ".aplod" + options, dir_).code, 0) << name;
  }

  const CliRun submit = aplod("batch list.txt -o out --scheduler slurm --jobs 6" + options, dir_);
  ASSERT_EQ(submit.code, 0) << submit.out << submit.err;
  const json plan = json::parse(test::readAll(dir_.file("out/batch.json")));
  const std::string array = plan["array_job"], gather = plan["gather_job"];
  ASSERT_FALSE(array.empty());
  ASSERT_FALSE(gather.empty());
  const std::string script = test::readAll(dir_.file("out/slurm/array.sbatch"));
  EXPECT_NE(script.find("#SBATCH --array=0-5%6"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --cpus-per-task=1"), std::string::npos) << script;
  EXPECT_NE(script.find("#SBATCH --kill-on-invalid-dep=yes"), std::string::npos) << script;
  EXPECT_EQ(jobField(gather, "Dependency").rfind("afterany:" + array, 0), 0u) << jobField(gather, "Dependency");
  // While its jobs run, the batch is not planned again.
  const CliRun early = aplod("batch list.txt -o out --scheduler slurm --jobs 6" + options, dir_);
  EXPECT_EQ(early.code, 1);
  EXPECT_NE(early.err.find("Slurm jobs are still queued or running (array " + array), std::string::npos) << early.err;

  // Task 0 (slow) cancelled once its build runs.
  ASSERT_TRUE(waitFor(60,
                      [&] {
                        const std::string status = test::readAll(dir_.file("out/status/slow.json"));
                        return status.find("\"running\"") != std::string::npos &&
                               fs::exists(dir_.path() / "out/logs/slow.log");
                      }))
      << "the slow asset's task never ran: " << shell("squeue 2>&1");
  std::this_thread::sleep_for(std::chrono::milliseconds(500));  // into the build
  shell("scancel " + array + "_0");
  ASSERT_TRUE(waitFor(120, [&] { return jobDone(gather); })) << shell("squeue 2>&1");
  EXPECT_EQ(jobField(gather, "ExitCode"), "2:0");  // the gather exits with the number failed

  std::map<std::string, BatchRow> rows = readBatchCsv(dir_.file("out/batch.csv"));
  ASSERT_EQ(rows.size(), 6u) << test::readAll(dir_.file("out/batch.csv"));
  for (const std::string& name : good) {
    const std::string stem = fs::path(name).stem().string();
    EXPECT_EQ(rows[stem].status, "ok") << stem << ": " << rows[stem].error;
    // Bit-identical to the local build: every mesh and map file's SHA-256, as the manifests record them.
    const json remote = json::parse(test::readAll(dir_.file("out/" + stem + ".aplod/manifest.json")));
    const json local = json::parse(test::readAll(dir_.file("local/" + stem + ".aplod/manifest.json")));
    EXPECT_EQ(remote["files"], local["files"]) << stem;
    EXPECT_GE(remote["files"].size(), 3u) << stem;  // lod_0.ply, lod_1.ply and a map at least
  }
  EXPECT_EQ(rows["bad"].status, "failed");
  EXPECT_NE(rows["bad"].error.find("lacks x, y or z"), std::string::npos) << rows["bad"].error;
  EXPECT_EQ(rows["slow"].status, "failed");
  EXPECT_NE(rows["slow"].error.find("CANCELLED"), std::string::npos) << rows["slow"].error;
  EXPECT_FALSE(fs::exists(dir_.path() / "out/slow.aplod"));  // absent: the asset is written whole or not at all
  const CliRun status = aplod("batch --status out", dir_);
  EXPECT_EQ(status.code, 0) << status.err;
  EXPECT_NE(status.out.find("2 failed 4 ok"), std::string::npos) << status.out;

  // The rerun builds the two failed only.
  const CliRun again = aplod("batch list.txt -o out --scheduler slurm --jobs 6" + options, dir_);
  ASSERT_EQ(again.code, 0) << again.out << again.err;
  const json plan2 = json::parse(test::readAll(dir_.file("out/batch.json")));
  ASSERT_EQ(plan2["build"].size(), 2u);
  EXPECT_EQ(plan2["build"][0]["name"], "slow");
  EXPECT_EQ(plan2["build"][1]["name"], "bad");
  EXPECT_NE(test::readAll(dir_.file("out/slurm/array.sbatch")).find("--array=0-1%2"), std::string::npos);
  ASSERT_TRUE(waitFor(120, [&] { return jobDone(plan2["gather_job"].get<std::string>()); })) << shell("squeue 2>&1");
  rows = readBatchCsv(dir_.file("out/batch.csv"));
  EXPECT_EQ(rows["slow"].status, "ok") << rows["slow"].error;
  EXPECT_EQ(rows["bad"].status, "failed");
  for (const std::string& name : good) EXPECT_EQ(rows[fs::path(name).stem().string()].status, "skipped") << name;
}

}  // namespace
}  // namespace aplod
