// aplod batch: many meshes built as one batch, each `aplod build` in a process of its own,
// on this machine (a pool of --jobs builds bounded together by --max-memory) or as a Slurm
// array job; resumable, with one report.
//
// OUTDIR holds, per asset NAME: NAME.aplod (the asset), NAME.glb (its glTF export),
// status/NAME.json (its state, written atomically: running, then ok or failed with the
// figures or the error), logs/NAME.log (the build's output), thumbs/NAME.png and, with
// --sweep, NAME.sweep/ (the sweep's report). For the whole batch: batch.json (the plan:
// the assets, their options and the settings; what a Slurm task reads), batch.csv and
// index.html (one row per asset), and under slurm/ the sbatch scripts and the tasks' output.
//
// An asset is up to date, and skipped, when its manifest records the source's SHA-256, the
// options the batch would build it with and this aplod's version, and its GLB is there: a
// rerun after a crash, a kill or a change of settings redoes only what changed.
#pragma once

#include <cstdint>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "util/result.h"

namespace aplod {

struct BatchAsset {
  std::string name;  // OUTDIR/NAME.aplod
  std::string mesh;  // absolute
  // Its canonical build options ("--name=value", sorted by name; AssetManifest::
  // build_options): the batch's, with the asset's own over them.
  std::vector<std::string> options;
};

// What is wrong with a set of build options (canonical), if anything: the build's own check.
using BuildOptionCheck = std::function<std::optional<std::string>(const std::vector<std::string>& options)>;

// The meshes a list names, each with its options. LIST is
// - a folder: every mesh file in it (.obj .ply .off .stl .gltf .glb), by name;
// - a .json file: {"options": {NAME: VALUE, ...}, "assets": [ASSET, ...]} or the array of
//   assets alone, each "path" or {"mesh": "path", "name": "NAME", "options": {...}}; an
//   option's value is a string or a number, a flag's true (false: not given);
// - any other file: one mesh path per line, '#' starting a comment.
// Relative paths are relative to the list's folder; an asset's name is its file's stem
// unless given. `options` are the batch's build options, canonical. Errors name the list
// and the entry: a missing mesh, two assets of one name, an option the build refuses.
Result<std::vector<BatchAsset>> readBatchList(const std::string& list, const std::vector<std::string>& options,
                                              const BuildOptionCheck& check);

// The canonical form of options as name -> values (a flag: one empty value): sorted by
// name, "--name" for a flag, "--name=value" for each value.
std::vector<std::string> canonicalBuildOptions(
    const std::vector<std::pair<std::string, std::vector<std::string>>>& options);

struct BatchSettings {
  std::string out_dir;    // absolute once the batch starts
  std::string program;    // aplod's executable, absolute (the builds and the Slurm tasks run it)
  std::string generator;  // "aplod 0.1.0", as manifests record it
  int threads = 1;        // each build's
  int jobs = 1;           // builds at once (local), tasks at once (Slurm: --array=...%jobs)
  int chunk = 1;          // Slurm: assets per array task
  // Local: every running build's estimated memory together at most this (one build always
  // runs), and each build's own --max-memory. 0: no bound.
  uint64_t max_memory = 0;
  uint64_t task_memory = 0;  // Slurm: each task's --mem (0: from the largest build estimate)
  bool rebuild = false;      // build every asset, up to date or not
  bool sweep = false;        // also sweep each built asset into NAME.sweep/
  std::string sweep_sizes = "256,64,16";
  enum class Scheduler { Local, Slurm } scheduler = Scheduler::Local;
  bool dry_run = false;    // Slurm: write the scripts, do not submit them
  std::string partition;   // Slurm: the partition (empty: the cluster's default)
  std::string time_limit;  // Slurm: each task's --time (empty: the partition's)
};

// One asset's state (OUTDIR/status/NAME.json).
struct AssetStatus {
  std::string asset;
  std::string state;  // running, ok, failed, skipped
  double seconds = 0;
  double started = 0, finished = 0;  // Unix times of the build's start and end (0: not yet)
  uint64_t peak_bytes = 0;
  std::vector<size_t> triangles;  // per level, the full mesh first
  uint64_t map_bytes = 0;         // the maps' files
  std::string error;              // one line, for failed
  std::string host;
  long pid = 0;
  std::string slurm_task;  // "JOB_TASK" under Slurm
};

// What a batch run did.
struct BatchResult {
  size_t ok = 0, failed = 0, skipped = 0;
  std::string array_job, gather_job;  // Slurm: the submitted jobs' ids (empty with dry_run)
  std::vector<std::string> scripts;   // Slurm: the sbatch scripts written
};

using BatchLog = std::function<void(const std::string& line)>;

// Runs the batch: decides what is up to date (skipped rows), writes batch.json, then builds
// the rest on the local pool and writes batch.csv and index.html, or writes and submits the
// Slurm array and its gather job (which writes them when the array is done).
Result<BatchResult> runBatch(const std::vector<BatchAsset>& assets, const BatchSettings& settings, const BatchLog& log);

// A Slurm array task: builds its chunk of OUTDIR's plan (as runBatch's local pool builds
// one asset).
Result<void> runBatchTask(const std::string& out_dir, int task, const BatchLog& log);

// The gather job: every asset without a final state (its task was killed for time or
// memory, cancelled or lost with its node) becomes failed with the reason the scheduler
// gives; then batch.csv and index.html. Returns the counts.
Result<BatchResult> gatherBatch(const std::string& out_dir, const BatchLog& log);

// `aplod batch --status`: the jobs' states (squeue, scontrol) and each asset's.
Result<std::string> batchStatus(const std::string& out_dir);

// The estimated peak memory of building `mesh` with `options` (the build's own model,
// pipeline/memory_model.h, from the loaded mesh; from the file's size where it does not load).
uint64_t estimateBuildMemory(const std::string& mesh, const std::vector<std::string>& options);

}  // namespace aplod
