#include "benchmark/cluster/slurm.h"

#include <unistd.h>

#include <fstream>
#include <set>
#include <sstream>

#include "benchmark/cluster/program.h"
#include "benchmark/runner.h"
#include "benchmark/store/store_location.h"
#include "util/input_error.h"
#include "util/output_file.h"

namespace vo::cluster {
namespace {

namespace fs = std::filesystem;

std::string Quoted(const fs::path& p) { return ShellQuote(p.string()); }

// What a shard store says about its shard's run.
struct ShardStoreInfo {
  bool exists = false;
  std::string error;  // the store could not be read
  std::optional<RunRecord> run;
  std::size_t stored = 0, ok = 0, failed = 0;
  std::optional<std::size_t> selected;
};

ShardStoreInfo ReadShardStore(const fs::path& path, std::size_t shard, std::size_t tasks) {
  ShardStoreInfo info;
  std::error_code ec;
  info.exists = fs::is_regular_file(path, ec);
  if (!info.exists) return info;
  try {
    ResultsStore store(path.string());
    const std::string label = ShardLabel(shard, tasks);
    for (const RunRecord& r : store.Runs()) {
      if (r.shard == label) info.run = r;  // the newest: Runs() is in id order
    }
    if (!info.run) return info;
    for (const SequenceRecord& s : store.Sequences(info.run->id)) {
      ++info.stored;
      ++(s.status == SequenceStatus::kOk ? info.ok : info.failed);
    }
    const nlohmann::json& options = info.run->options;
    if (options.is_object() && options.contains("selected") && options["selected"].is_number_unsigned()) {
      info.selected = options["selected"].get<std::size_t>();
    }
  } catch (const InputError& e) {
    info.error = e.what();
  }
  return info;
}

std::string Counted(const ShardStoreInfo& info) {
  return std::to_string(info.stored) + " of " + (info.selected ? std::to_string(*info.selected) : std::string("?")) +
         " sequences stored";
}

// Why a shard whose task has ended did not finish.
std::string Unfinished(const ShardStoreInfo& info) {
  if (!info.error.empty()) return "shard store unreadable: " + info.error;
  if (!info.exists) return "no shard store (the task never started, or its store is gone)";
  if (!info.run) return "no run of this shard in its store (the task stopped before its run began)";
  if (info.run->status == "interrupted") {
    return "run " + std::to_string(info.run->id) + " interrupted (signal or store failure): " + Counted(info);
  }
  return "run " + std::to_string(info.run->id) + " never finished (the task was killed): " + Counted(info);
}

bool IsPendingState(const std::string& s) {
  static const std::set<std::string> pending = {"PENDING", "CONFIGURING", "REQUEUED", "REQUEUE_HOLD", "REQUEUE_FED",
                                                "RESV_DEL_HOLD"};
  return pending.count(s) > 0;
}
bool IsRunningState(const std::string& s) {
  static const std::set<std::string> running = {"RUNNING", "COMPLETING", "SIGNALING", "STAGE_OUT", "RESIZING",
                                                "SUSPENDED", "STOPPED"};
  return running.count(s) > 0;
}

// Batch scripts are written whole or not at all (util/output_file.h), then
// made executable so that they can be run by hand too.
void WriteScript(const fs::path& file, const std::string& text) {
  WriteFileAtomically(file, text);
  std::error_code ec;
  fs::permissions(file, fs::perms::owner_exec | fs::perms::group_exec | fs::perms::others_exec, fs::perm_options::add,
                  ec);
  if (ec) throw InputError(file.string() + ": cannot make the batch script executable (" + ec.message() + ")");
}

std::string Header(const SlurmSubmission& s, const std::string& name, const std::string& output,
                   const std::vector<std::string>& extra) {
  std::ostringstream o;
  o << "#SBATCH --job-name=" << name << "\n"
    << "#SBATCH --output=" << (s.directory / "logs" / output).string() << "\n"
    << "#SBATCH --open-mode=append\n"
    << "#SBATCH --chdir=" << s.working_directory.string() << "\n";
  for (const std::string& a : extra) o << "#SBATCH " << a << "\n";
  return o.str();
}

std::string Exports(const SlurmSubmission& s) {
  std::string out;
  for (const auto& [name, value] : s.environment) out += "export " + name + "=" + ShellQuote(value) + "\n";
  return out;
}

// sbatch --parsable prints "jobid" or "jobid;cluster".
std::string JobId(const std::string& out) {
  std::string line = FirstLine(out);
  const std::size_t semicolon = line.find(';');
  return semicolon == std::string::npos ? line : line.substr(0, semicolon);
}

std::string SbatchFailure(const ProgramResult& r, const char* what) {
  std::string message = FirstLine(r.err);
  if (message.empty()) message = FirstLine(r.out);
  if (message.empty()) message = "exit status " + std::to_string(r.exit_code);
  return std::string("sbatch refused the ") + what + ": " + message;
}

}  // namespace

std::string ShellQuote(const std::string& text) {
  std::string out = "'";
  for (const char c : text) {
    if (c == '\'') {
      out += "'\\''";
    } else {
      out += c;
    }
  }
  return out + "'";
}

fs::path DefaultSubmissionDirectory(const std::string& target) {
  if (store::IsPostgresUrl(target)) {
    std::string database = target.substr(target.find("://") + 3);
    const std::size_t slash = database.find('/');
    database = slash == std::string::npos ? std::string("postgres") : database.substr(slash + 1);
    database = database.substr(0, database.find_first_of("?#"));
    for (char& c : database) {
      if (!std::isalnum(static_cast<unsigned char>(c)) && c != '-' && c != '_') c = '_';
    }
    return fs::absolute("vo-bench-slurm-" + (database.empty() ? std::string("postgres") : database));
  }
  fs::path p = fs::absolute(target);
  return p.replace_extension(".slurm");
}

fs::path ShardStorePath(const fs::path& directory, std::size_t shard) {
  return directory / "shards" / ("shard-" + std::to_string(shard) + ".db");
}

std::string ShardsScript(const SlurmSubmission& s) {
  std::ostringstream o;
  o << "#!/bin/bash\n"
    << "# Written by `vo-bench submit`: " << s.tasks << " shard tasks of one `vo-bench run`, each into its own store.\n"
    << "# Re-submit with submit.sh (the merge job too) or `sbatch " << (s.directory / "shards.sbatch").string()
    << "`;\n# every task resumes its shard's run, and a finished shard has nothing left to do.\n"
    << "#SBATCH --array=0-" << (s.tasks - 1) << "\n"
    // A preempted or failed node's task is queued again and resumes.
    << "#SBATCH --requeue\n"
    << Header(s, s.job_name, "shard-%a.out", s.sbatch_args) << Exports(s)
    << "shard=\"${SLURM_ARRAY_TASK_ID:?run this script with sbatch: it is a job array}\"\n"
    << "exec " << Quoted(s.vo_bench) << " run";
  for (const std::string& a : s.run_arguments) o << " " << ShellQuote(a);
  o << " --shard \"$shard/" << s.tasks << "\" --resume --db " << Quoted(s.directory / "shards") << "\"/shard-$shard.db\"\n";
  return o.str();
}

std::string MergeScript(const SlurmSubmission& s, std::int64_t submission_id) {
  std::ostringstream o;
  o << "#!/bin/bash\n"
    << "# Written by `vo-bench submit`: merges the shard stores of submission " << submission_id
    << " into the target store\n# and records which shards finished. Runs after every shard task "
       "(--dependency=afterany).\n"
    << Header(s, s.job_name + "-merge", "merge.out", s.merge_sbatch_args) << Exports(s) << "exec "
    << Quoted(s.vo_bench) << " merge --submission " << submission_id << " " << ShellQuote(s.target) << "\n";
  return o.str();
}

std::string ResubmitScript(const SlurmSubmission& s) {
  std::ostringstream o;
  o << "#!/bin/sh\n"
    << "# Written by `vo-bench submit`: submits the shard array and, depending on it, the merge job.\n"
    << "set -e\n"
    << "job=$(sbatch --parsable " << Quoted(s.directory / "shards.sbatch") << ")\n"
    << "sbatch --parsable --dependency=afterany:\"${job%%;*}\" " << Quoted(s.directory / "merge.sbatch") << "\n";
  return o.str();
}

SubmissionFiles WriteSlurmScripts(const SlurmSubmission& s, std::int64_t submission_id) {
  std::error_code ec;
  for (const fs::path& d : {s.directory, s.directory / "shards", s.directory / "logs"}) {
    fs::create_directories(d, ec);
    if (ec) throw InputError(d.string() + ": cannot create the submission folder (" + ec.message() + ")");
  }
  SubmissionFiles files{s.directory / "shards.sbatch", s.directory / "merge.sbatch", s.directory / "submit.sh"};
  WriteScript(files.shards, ShardsScript(s));
  WriteScript(files.merge, MergeScript(s, submission_id));
  WriteScript(files.resubmit, ResubmitScript(s));
  return files;
}

void CheckSlurmClient() {
  if (FindInPath("sbatch").empty()) {
    throw InputError("sbatch not found in PATH: `vo-bench submit --scheduler slurm` needs Slurm's client commands "
                     "(Debian: slurm-client) on this machine");
  }
}

SubmittedJobs SubmitSlurm(const SubmissionFiles& files) {
  CheckSlurmClient();
  SubmittedJobs jobs;
  const ProgramResult array = RunProgram({"sbatch", "--parsable", files.shards.string()});
  if (!array.started) throw InputError("sbatch could not be started");
  if (array.exit_code != 0 || JobId(array.out).empty()) throw InputError(SbatchFailure(array, "job array"));
  jobs.array_job = JobId(array.out);
  const ProgramResult merge =
      RunProgram({"sbatch", "--parsable", "--dependency=afterany:" + jobs.array_job, files.merge.string()});
  if (merge.exit_code != 0 || JobId(merge.out).empty()) {
    const ProgramResult cancel = RunProgram({"scancel", jobs.array_job});
    std::string message = SbatchFailure(merge, "merge job");
    message += cancel.started && cancel.exit_code == 0
                   ? "; the job array " + jobs.array_job + " was cancelled"
                   : "; cancel the job array yourself: scancel " + jobs.array_job;
    throw InputError(message);
  }
  jobs.merge_job = JobId(merge.out);
  return jobs;
}

std::optional<std::map<std::size_t, std::string>> SlurmTaskStates(const std::string& array_job) {
  if (array_job.empty() || FindInPath("squeue").empty()) return std::nullopt;
  const ProgramResult r = RunProgram({"squeue", "--noheader", "--array", "--states=all", "--jobs=" + array_job,
                                      "--format=%K %T"});
  std::map<std::size_t, std::string> states;
  if (r.exit_code != 0) {
    // The controller forgot the job (MinJobAge passed): every task ended.
    if (r.err.find("Invalid job id") != std::string::npos) return states;
    return std::nullopt;
  }
  std::istringstream lines(r.out);
  std::string task, state;
  while (lines >> task >> state) {
    if (!task.empty() && std::isdigit(static_cast<unsigned char>(task[0]))) states[std::stoul(task)] = state;
  }
  return states;
}

std::vector<ShardStatus> ShardStatuses(const SubmissionRecord& submission,
                                       const std::optional<std::map<std::size_t, std::string>>& queue) {
  std::vector<ShardStatus> out;
  for (std::size_t i = 0; i < submission.tasks; ++i) {
    ShardStatus st;
    st.shard = i;
    if (queue) {
      if (const auto it = queue->find(i); it != queue->end()) st.scheduler_state = it->second;
    }
    const ShardStoreInfo info = ReadShardStore(ShardStorePath(submission.directory, i), i, submission.tasks);
    const ShardOutcome* merged = nullptr;
    for (const ShardOutcome& o : submission.shards) {
      if (o.shard == i) merged = &o;
    }
    if (info.run) {
      st.stored = info.stored;
      st.ok = info.ok;
      st.failed = info.failed;
      st.selected = info.selected;
    } else if (merged != nullptr) {
      st.stored = merged->stored;
      st.ok = merged->ok;
      st.failed = merged->failed;
      st.selected = merged->selected;
    }
    // A task the queue lists as ended, or that it forgot, has ended; without
    // the queue, a merge record says the same.
    const bool ended = (queue && !IsPendingState(st.scheduler_state) && !IsRunningState(st.scheduler_state)) ||
                       (!queue && merged != nullptr);
    if (IsPendingState(st.scheduler_state)) {
      st.state = "pending";
      if (info.run) st.detail = "queued again; resumes run " + std::to_string(info.run->id);
    } else if (IsRunningState(st.scheduler_state)) {
      st.state = "running";
    } else if (info.run && info.run->status == "finished") {
      st.state = "done";
    } else if (ended) {
      st.state = "failed";
      st.detail = info.exists || merged == nullptr ? Unfinished(info) : merged->detail;
      if (!st.scheduler_state.empty()) st.detail = "task " + st.scheduler_state + "; " + st.detail;
    } else if (info.run) {
      // No scheduler to ask: the store's word.
      st.state = info.run->status == "running" ? "running" : "failed";
      if (st.state == "failed") st.detail = Unfinished(info);
    } else {
      st.state = "pending";
    }
    out.push_back(std::move(st));
  }
  return out;
}

std::vector<ShardOutcome> MergeSubmission(ResultsStore& target, const SubmissionRecord& submission,
                                          const std::function<void(const std::string&)>& progress) {
  std::vector<ShardOutcome> outcomes;
  for (std::size_t i = 0; i < submission.tasks; ++i) {
    ShardOutcome o;
    o.shard = i;
    const fs::path path = ShardStorePath(submission.directory, i);
    o.store = path.string();
    const ShardStoreInfo info = ReadShardStore(path, i, submission.tasks);
    std::string merged;
    if (info.exists && info.error.empty()) {
      MergeSummary summary;
      target.MergeFrom(path.string(), &summary);
      merged = ": " + std::to_string(summary.runs_copied) + " new run(s), " + std::to_string(summary.sequences_copied) +
               " sequence(s) copied";
    }
    o.stored = info.stored;
    o.ok = info.ok;
    o.failed = info.failed;
    o.selected = info.selected;
    if (info.run && info.run->status == "finished") {
      o.state = "done";
    } else {
      o.state = "failed";
      o.detail = Unfinished(info);
    }
    if (progress) progress("shard " + std::to_string(i) + ": " + o.state + (o.detail.empty() ? "" : " (" + o.detail + ")") + merged);
    outcomes.push_back(std::move(o));
  }
  target.RecordShardOutcomes(submission.id, outcomes);
  return outcomes;
}

}  // namespace vo::cluster
