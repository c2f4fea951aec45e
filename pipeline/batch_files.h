// aplod batch's files (pipeline/batch.h): the plan, the per-asset status files, the report,
// and the Slurm back-end; shared by batch.cpp and batch_slurm.cpp.
#pragma once

#include <string>
#include <utility>
#include <vector>

#include "pipeline/batch.h"

namespace aplod {

// OUTDIR/batch.json.
struct BatchPlan {
  BatchSettings settings;
  std::vector<BatchAsset> all;     // every asset of the list, in its order
  std::vector<BatchAsset> assets;  // those to build (a Slurm array's tasks, in order)
  std::string array_job, gather_job;
  size_t chunk() const { return static_cast<size_t>(std::max(1, settings.chunk)); }  // assets a task
  size_t tasks() const { return (assets.size() + chunk() - 1) / chunk(); }
};

// Where one asset's files go.
class BatchPaths {
 public:
  BatchPaths(std::string out_dir, std::string name) : out_(std::move(out_dir)), name_(std::move(name)) {}
  std::string asset() const { return out_ + "/" + name_ + ".aplod"; }
  std::string manifest() const { return asset() + "/manifest.json"; }
  std::string glb() const { return out_ + "/" + name_ + ".glb"; }
  std::string status() const { return out_ + "/status/" + name_ + ".json"; }
  std::string log() const { return out_ + "/logs/" + name_ + ".log"; }
  std::string thumbnail() const { return out_ + "/thumbs/" + name_ + ".png"; }
  std::string sweep() const { return out_ + "/" + name_ + ".sweep"; }

 private:
  std::string out_, name_;
};

std::string planPath(const std::string& out_dir);

// OUTDIR/.batch.lock held (flock) for as long as the object lives: one aplod batch at a time
// writes a batch's plan and report (a second is refused, naming the first's process).
// Slurm's tasks do not take it: each writes its own assets' files.
class BatchLock {
 public:
  static Result<BatchLock> take(const std::string& out_dir);
  BatchLock(BatchLock&& other) noexcept : fd_(std::exchange(other.fd_, -1)) {}
  BatchLock& operator=(BatchLock&&) = delete;
  ~BatchLock();

 private:
  explicit BatchLock(int fd) : fd_(fd) {}
  int fd_ = -1;
};
Result<void> writePlan(const BatchPlan& plan);
Result<BatchPlan> readPlan(const std::string& out_dir);
Result<void> writeStatus(const std::string& path, const AssetStatus& status);
Result<AssetStatus> readStatus(const std::string& path);
// batch.csv and index.html, one row per asset of the plan from its status file.
Result<void> writeReport(const BatchPlan& plan);
// The counts of the plan's status files.
BatchResult countStates(const BatchPlan& plan);

// The Slurm back-end (batch_slurm.cpp): writes the array and gather scripts and, unless
// settings.dry_run, submits them; the plan (with the jobs' ids) is written before the array
// runs.
Result<BatchResult> submitSlurm(BatchPlan& plan, BatchResult result, const BatchLog& log);
// The Slurm jobs of OUTDIR's last plan that have not ended ("array N, gather job M STATE"),
// empty when none (or no Slurm, or no plan).
std::string slurmJobsActive(const std::string& out_dir);

namespace batch_detail {
// Whether the asset's manifest matches its source, options and aplod's version, its GLB is
// there, and its status says its last build here finished (ok or skipped).
bool upToDate(const BatchSettings& settings, const BatchAsset& asset);
// Builds one asset in a child `aplod build` (then its thumbnail and sweep), its status file
// written as running first and as ok or failed last.
AssetStatus buildOne(const BatchSettings& settings, const BatchAsset& asset, const std::string& slurm_task,
                     const BatchLog& log);
}  // namespace batch_detail

}  // namespace aplod
