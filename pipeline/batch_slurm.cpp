// aplod batch's Slurm back-end: an sbatch array of tasks (`aplod batch --task I OUTDIR`, one
// or --chunk assets each) and a gather job that depends on the whole array (afterany) and
// writes the report (`aplod batch --gather OUTDIR`).
#include <algorithm>
#include <filesystem>
#include <map>

#include <tbb/blocked_range.h>
#include <tbb/parallel_reduce.h>

#include "pipeline/batch_files.h"
#include "util/child_process.h"
#include "util/file_io.h"
#include "util/format.h"
#include "util/memory.h"
#include "util/text_scan.h"

namespace aplod {

namespace fs = std::filesystem;

namespace {

std::string shellQuoted(const std::string& s) {
  std::string out = "'";
  for (char c : s) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

// sbatch --parsable prints "ID" or "ID;CLUSTER".
std::string jobId(const std::string& output) {
  std::string id = output.substr(0, output.find_first_of(";\n"));
  id.erase(std::remove_if(id.begin(), id.end(), [](unsigned char c) { return std::isspace(c); }), id.end());
  return id;
}

Result<std::string> submit(const std::vector<std::string>& args) {
  std::vector<std::string> argv = {"sbatch", "--parsable"};
  argv.insert(argv.end(), args.begin(), args.end());
  ChildRun run;
  std::string errors;
  const std::string out = commandOutput(argv, run, &errors);
  const std::string id = jobId(out);
  if (!run.ok || id.empty() || id.find_first_not_of("0123456789") != std::string::npos) {
    std::string why = errors.substr(0, errors.find('\n'));
    return Error{"slurm: sbatch " + args.back() + " failed (" + describeChildEnd(run) + ")" +
                 (why.empty() ? "" : ": " + why)};
  }
  return id;
}

struct TaskState {
  std::string state, reason, exit_code;
};

// `scontrol show job -o JOB`'s records, one line each (Slurm keeps a finished job's for
// MinJobAge); none where scontrol fails or does not know the job.
std::vector<std::string> jobRecords(const std::string& job) {
  ChildRun run;
  const std::string text = commandOutput({"scontrol", "show", "job", "-o", job}, run);
  std::vector<std::string> records;
  LineReader lines(text);
  for (std::string_view line; run.ok && lines.next(line);)
    if (!trim(line).empty()) records.emplace_back(line);
  return records;
}

// The value of KEY=VALUE in a record ("" where it has none).
std::string recordField(const std::string& record, const std::string& key) {
  const size_t at = record.find(" " + key + "=");
  if (at == std::string::npos) return "";
  const size_t from = at + key.size() + 2;
  return record.substr(from, record.find(' ', from) - from);
}

// Every array task's state: task index -> state. Pending tasks still grouped in one record
// ("0-5%2") are left out.
std::map<int, TaskState> arrayStates(const std::string& job) {
  std::map<int, TaskState> states;
  for (const std::string& record : jobRecords(job)) {
    const std::string task = recordField(record, "ArrayTaskId");
    if (task.empty() || task.find_first_not_of("0123456789") != std::string::npos) continue;
    states[std::stoi(task)] = {recordField(record, "JobState"), recordField(record, "Reason"),
                               recordField(record, "ExitCode")};
  }
  return states;
}

std::string jobState(const std::string& job) {
  if (job.empty()) return "";
  const std::vector<std::string> records = jobRecords(job);
  const std::string state = records.empty() ? "" : recordField(records.front(), "JobState");
  if (state.empty()) return "unknown to Slurm";
  // The gather job exits with the number of failed assets.
  const std::string exit_code = recordField(records.front(), "ExitCode");
  return exit_code.empty() || exit_code == "0:0" ? state : state + " (exit code " + exit_code + ")";
}

}  // namespace

std::string slurmJobsActive(const std::string& out_dir) {
  auto plan = readPlan(out_dir);
  if (!plan || plan.value().gather_job.empty()) return "";
  // The gather job ends last: while it has not, the array may still be writing assets.
  const std::string state = jobState(plan.value().gather_job);
  if (state != "PENDING" && state != "RUNNING" && state != "CONFIGURING" && state != "SUSPENDED") return "";
  return "array " + plan.value().array_job + ", gather job " + plan.value().gather_job + " " + state;
}

Result<BatchResult> submitSlurm(BatchPlan& plan, BatchResult result, const BatchLog& log) {
  BatchSettings& s = plan.settings;
  if (plan.assets.empty()) {
    if (auto ok = writePlan(plan); !ok) return ok.error();
    if (auto ok = writeReport(plan); !ok) return ok.error();
    if (log) log("slurm: every asset is up to date; nothing submitted");
    return result;
  }
  // One --mem for every task: the largest build's estimate (the build's own model) with room,
  // since the model is of the resident set and Slurm counts the page cache of what a task
  // writes; each build refuses what it estimates beyond it (--max-memory) instead of being
  // killed.
  if (s.task_memory == 0) {
    // The meshes loaded in parallel (each freed before the next on its thread).
    const uint64_t most = tbb::parallel_reduce(
        tbb::blocked_range<size_t>(0, plan.assets.size(), 1), uint64_t{0},
        [&](const tbb::blocked_range<size_t>& r, uint64_t m) {
          for (size_t i = r.begin(); i != r.end(); ++i)
            m = std::max(m, estimateBuildMemory(plan.assets[i].mesh, plan.assets[i].options));
          return m;
        },
        [](uint64_t a, uint64_t b) { return std::max(a, b); });
    s.task_memory = std::max<uint64_t>(256 * kMiB, most + most / 2);
  }
  s.task_memory = (s.task_memory + kMiB - 1) / kMiB * kMiB;
  s.max_memory = s.task_memory;
  plan.array_job.clear(), plan.gather_job.clear();
  if (auto ok = writePlan(plan); !ok) return ok.error();

  const std::string dir = s.out_dir + "/slurm";
  const size_t tasks = plan.tasks();
  const int at_once = std::max(1, std::min<int>(s.jobs, static_cast<int>(tasks)));
  std::string common;
  if (!s.partition.empty()) common += "#SBATCH --partition=" + s.partition + "\n";
  if (!s.time_limit.empty()) common += "#SBATCH --time=" + s.time_limit + "\n";
  const std::string array_script = dir + "/array.sbatch", gather_script = dir + "/gather.sbatch";
  const std::string array =
      "#!/bin/sh\n"
      "# aplod batch: one task per " +
      (s.chunk > 1 ? std::to_string(s.chunk) + " assets" : std::string("asset")) + " of " + planPath(s.out_dir) +
      "; written by " + s.generator +
      ".\n"
      "#SBATCH --job-name=aplod-batch\n"
      "#SBATCH --array=0-" +
      std::to_string(tasks - 1) + "%" + std::to_string(at_once) +
      "\n"
      "#SBATCH --cpus-per-task=" +
      std::to_string(s.threads) + "\n#SBATCH --mem=" + std::to_string(s.task_memory / kMiB) +
      "M\n"
      "#SBATCH --kill-on-invalid-dep=yes\n"
      "#SBATCH --output=" +
      dir + "/task-%a.out\n" + common + "exec " + shellQuoted(s.program) + " batch --task \"$SLURM_ARRAY_TASK_ID\" " +
      shellQuoted(s.out_dir) + "\n";
  const std::string gather =
      "#!/bin/sh\n"
      "# aplod batch: after every task of the array (afterany), batch.csv and index.html.\n"
      "#SBATCH --job-name=aplod-batch-gather\n"
      "#SBATCH --cpus-per-task=1\n#SBATCH --mem=256M\n"
      "#SBATCH --kill-on-invalid-dep=yes\n"
      "#SBATCH --output=" +
      dir + "/gather.out\n" + common + "exec " + shellQuoted(s.program) + " batch --gather " + shellQuoted(s.out_dir) +
      "\n";
  for (const auto& [path, text] : {std::pair{array_script, array}, std::pair{gather_script, gather}}) {
    if (auto ok = writeFileAtomic(path, text); !ok) return ok.error();
    std::error_code ec;
    fs::permissions(path, fs::perms::owner_exec | fs::perms::group_exec, fs::perm_options::add, ec);
    result.scripts.push_back(path);
  }
  if (s.dry_run) {
    if (log)
      log("slurm: " + std::to_string(tasks) + " tasks written, not submitted (--dry-run): sbatch " + array_script +
          ", then sbatch --dependency=afterany:JOB --kill-on-invalid-dep=yes " + gather_script);
    return result;
  }
  auto array_job = submit({array_script});
  if (!array_job) return array_job.error();
  auto gather_job = submit({"--dependency=afterany:" + array_job.value(), "--kill-on-invalid-dep=yes", gather_script});
  if (!gather_job) return gather_job.error();
  plan.array_job = result.array_job = array_job.value();
  plan.gather_job = result.gather_job = gather_job.value();
  if (auto ok = writePlan(plan); !ok) return ok.error();
  if (log)
    log("slurm: job " + plan.array_job + " (" + std::to_string(tasks) + " tasks, " + std::to_string(at_once) +
        " at once, " + std::to_string(s.threads) + " CPUs and " + memoryText(s.task_memory) + " each), gather job " +
        plan.gather_job + "; aplod batch --status " + s.out_dir);
  return result;
}

Result<BatchResult> gatherBatch(const std::string& out_dir, const BatchLog& log) {
  auto read = readPlan(out_dir);
  if (!read) return read.error();
  auto folder_lock = BatchLock::take(out_dir);
  if (!folder_lock) return folder_lock.error();
  BatchPlan& plan = read.value();
  const size_t chunk = plan.chunk();
  std::map<int, TaskState> states;
  if (!plan.array_job.empty()) states = arrayStates(plan.array_job);
  for (size_t i = 0; i < plan.assets.size(); ++i) {
    const BatchAsset& a = plan.assets[i];
    const BatchPaths paths(plan.settings.out_dir, a.name);
    auto st = readStatus(paths.status());
    if (st && (st.value().state == "ok" || st.value().state == "failed")) continue;
    AssetStatus failed = st ? st.value() : AssetStatus{};
    failed.asset = a.name;
    failed.state = "failed";
    const int task = static_cast<int>(i / chunk);
    const std::string name = "slurm task " + plan.array_job + "_" + std::to_string(task);
    if (const auto it = states.find(task); it != states.end())
      failed.error = name + " ended " + it->second.state +
                     (it->second.reason.empty() || it->second.reason == "None" ? "" : " (" + it->second.reason + ")") +
                     (it->second.exit_code.empty() ? "" : ", exit code " + it->second.exit_code) +
                     (st ? " during the build" : " before the build started");
    else
      failed.error = name + " left no final status and Slurm no longer knows its state";
    if (auto ok = writeStatus(paths.status(), failed); !ok) return ok.error();
    if (log) log(a.name + ": failed: " + failed.error);
  }
  if (auto ok = writeReport(plan); !ok) return ok.error();
  return countStates(plan);
}

Result<std::string> batchStatus(const std::string& out_dir) {
  auto read = readPlan(out_dir);
  if (!read) return read.error();
  const BatchPlan& plan = read.value();
  const BatchSettings& s = plan.settings;
  std::string out = "batch " + s.out_dir + ": " + std::to_string(plan.all.size()) + " assets, " +
                    std::to_string(plan.assets.size()) + " to build";
  std::map<int, TaskState> states;
  if (s.scheduler == BatchSettings::Scheduler::Slurm && !plan.array_job.empty()) {
    states = arrayStates(plan.array_job);
    std::map<std::string, int> count;
    for (const auto& [task, st] : states) ++count[st.state];
    const int known = static_cast<int>(states.size());
    out += "; slurm array " + plan.array_job + ":";
    for (const auto& [state, n] : count) out += " " + std::to_string(n) + " " + state;
    if (const int waiting = static_cast<int>(plan.tasks()) - known; waiting > 0)
      out += " " + std::to_string(waiting) + " PENDING";
    out += "; gather job " + plan.gather_job + " " + jobState(plan.gather_job);
  }
  out += "\n";
  const size_t chunk = plan.chunk();
  std::map<std::string, size_t> task_of;
  for (size_t i = 0; i < plan.assets.size(); ++i) task_of[plan.assets[i].name] = i / chunk;
  std::map<std::string, int> totals;
  for (const BatchAsset& a : plan.all) {
    auto st = readStatus(BatchPaths(s.out_dir, a.name).status());
    std::string state = st ? st.value().state : "pending";
    if (st && state == "running" && s.scheduler == BatchSettings::Scheduler::Slurm)
      if (const auto t = task_of.find(a.name); t != task_of.end())
        if (const auto it = states.find(static_cast<int>(t->second));
            it != states.end() && it->second.state != "RUNNING")
          state = "lost (task " + it->second.state + ")";
    ++totals[state.substr(0, state.find(' '))];
    out += "  " + a.name + std::string(a.name.size() < 24 ? 24 - a.name.size() : 1, ' ') + state;
    if (st && (st.value().state == "ok" || st.value().state == "failed"))
      out += ", " + secondsText(st.value().seconds) + ", " + memoryText(st.value().peak_bytes);
    if (st && !st.value().error.empty()) out += ": " + st.value().error;
    out += "\n";
  }
  out += "total:";
  for (const auto& [state, n] : totals) out += " " + std::to_string(n) + " " + state;
  std::error_code ec;
  if (fs::is_regular_file(fs::path(s.out_dir) / "batch.csv", ec)) out += "; report " + s.out_dir + "/index.html";
  return out + "\n";
}

}  // namespace aplod
