#pragma once

// `vo-bench submit --scheduler slurm` and what `vo-bench status` and the
// merge job know about a submission. A submission is one Slurm job array
// of shard tasks, each `vo-bench run ... --shard i/N --resume` into its own
// SQLite store under the submission folder, and one merge job that depends
// on the whole array (afterany, so it runs whether the tasks succeed or
// not) and merges the shard stores into the target store, recording which
// shards finished and which failed. Tasks are requeueable: a requeued or
// preempted task gets SIGTERM, stores nothing half-way, and its next start
// resumes the shard's run.
//
// The folder (next to a SQLite target: results.db -> results.slurm/):
//   shards.sbatch   the array, re-submittable by hand
//   merge.sbatch    the merge job
//   submit.sh       both, with the dependency: what `vo-bench submit` ran
//   shards/shard-<i>.db (+ .log)   the shard stores and method logs
//   logs/           Slurm's output of every task and of the merge job

#include <cstdint>
#include <filesystem>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "benchmark/results_store.h"

namespace vo::cluster {

struct SlurmSubmission {
  std::filesystem::path vo_bench;           // the executable the jobs run (absolute)
  std::string target;                       // store to merge into: absolute path, or a URL without a password
  std::filesystem::path directory;          // the submission folder (absolute)
  std::filesystem::path working_directory;  // the jobs' --chdir: where `vo-bench submit` ran
  std::size_t tasks = 0;
  std::vector<std::string> run_arguments;   // of `vo-bench run`, without --db, --shard, --resume
  std::vector<std::string> sbatch_args;        // extra #SBATCH lines of the array
  std::vector<std::string> merge_sbatch_args;  // extra #SBATCH lines of the merge job
  std::vector<std::pair<std::string, std::string>> environment;  // exported by the scripts
  std::string job_name = "vo-bench";
};

// The folder `vo-bench submit` uses when --dir is not given: next to a
// SQLite target (X.db -> X.slurm), ./vo-bench-slurm-<database> for a URL.
std::filesystem::path DefaultSubmissionDirectory(const std::string& target);
// The store of shard `shard`: DIR/shards/shard-<shard>.db.
std::filesystem::path ShardStorePath(const std::filesystem::path& directory, std::size_t shard);

// The texts of the three scripts (bash; every argument single-quoted).
std::string ShardsScript(const SlurmSubmission& s);
std::string MergeScript(const SlurmSubmission& s, std::int64_t submission_id);
std::string ResubmitScript(const SlurmSubmission& s);

struct SubmissionFiles {
  std::filesystem::path shards, merge, resubmit;
};
// Writes the scripts into s.directory (each to a temporary name, then
// renamed, so a script is never half-written) and creates shards/ and logs/.
// Throws InputError when the folder cannot be written.
SubmissionFiles WriteSlurmScripts(const SlurmSubmission& s, std::int64_t submission_id);

// Throws InputError with one line when sbatch is not in PATH.
void CheckSlurmClient();

struct SubmittedJobs {
  std::string array_job, merge_job;
};
// sbatch of the array, then of the merge job with --dependency=afterany on
// it. Throws InputError with one line when sbatch is missing or refuses
// either job; a refused merge job cancels the array already queued, so that
// nothing is left running without its merge.
SubmittedJobs SubmitSlurm(const SubmissionFiles& files);

// Slurm's state of each task of an array job, by task index, from squeue
// (PENDING, RUNNING, COMPLETED, CANCELLED, FAILED...; tasks that ended stay
// listed for the controller's MinJobAge). Empty when squeue knows the job
// no more (every task ended long ago); nullopt when squeue is missing or
// cannot reach the controller.
std::optional<std::map<std::size_t, std::string>> SlurmTaskStates(const std::string& array_job);

// A shard as `vo-bench status` shows it.
struct ShardStatus {
  std::size_t shard = 0;
  std::string state;            // pending, running, done, failed
  std::string scheduler_state;  // Slurm's task state, "" when unknown
  std::size_t stored = 0, ok = 0, failed = 0;
  std::optional<std::size_t> selected;
  std::string detail;
};

// Each shard's state from, in this order: Slurm's queue (a task pending or
// running is that), the shard's store (its run finished: done; unfinished
// and its task ended: failed), and the merge job's record (a shard store
// that never appeared). `queue` is SlurmTaskStates' answer.
std::vector<ShardStatus> ShardStatuses(const SubmissionRecord& submission,
                                       const std::optional<std::map<std::size_t, std::string>>& queue);

// The merge job: every shard store of the submission that exists is merged
// into `target` (MergeFrom, so a shard merged before only gains what it
// lacked), and every shard's outcome is recorded in the target's
// submission: done when its run finished, failed with the reason
// otherwise (no store, no run, interrupted or killed). `progress` gets one
// line per shard.
std::vector<ShardOutcome> MergeSubmission(ResultsStore& target, const SubmissionRecord& submission,
                                          const std::function<void(const std::string&)>& progress);

// Single-quoted for bash: 'it'\''s'.
std::string ShellQuote(const std::string& text);

}  // namespace vo::cluster
