#include <cstdio>
#include <cstdlib>
#include <exception>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

#include "benchmark/cluster/slurm.h"
#include "benchmark/results_store.h"
#include "benchmark/store/store_location.h"
#include "cli/arguments.h"
#include "cli/commands.h"
#include "cli/run_invocation.h"
#include "cli/table.h"
#include "util/input_error.h"
#include "util/output_file.h"

extern char** environ;

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

// The run arguments without --db (the tasks get their shard stores instead).
std::vector<std::string> WithoutDb(const std::vector<std::string>& args) {
  std::vector<std::string> out;
  for (std::size_t i = 0; i < args.size(); ++i) {
    if (args[i] == "--db") {
      ++i;
      continue;
    }
    if (args[i].rfind("--db=", 0) == 0) continue;
    out.push_back(args[i]);
  }
  return out;
}

// What the jobs need from this shell: vo-bench's own variables (method
// search path, dataset roots, the sample folder) and those the method's
// manifest requires, written into the scripts so that a re-submission from
// another shell runs the same thing. Credentials are not among them.
std::vector<std::pair<std::string, std::string>> JobEnvironment(const MethodManifest& method) {
  std::map<std::string, std::string> out;
  for (char** e = environ; *e != nullptr; ++e) {
    const std::string entry = *e;
    const std::size_t eq = entry.find('=');
    if (eq == std::string::npos) continue;
    const std::string name = entry.substr(0, eq);
    bool wanted = name.rfind("VO_BENCH_", 0) == 0;
    for (const auto& [variable, what] : method.requires_env) wanted = wanted || name == variable;
    if (wanted) out[name] = entry.substr(eq + 1);
  }
  return {out.begin(), out.end()};
}

std::string ReadAll(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// What a refused submission must leave as it found: the scripts of an
// earlier submission in the same folder, the folder itself, the store file.
class Undo {
 public:
  void KeepFile(const fs::path& file) {
    std::error_code ec;
    if (fs::is_regular_file(file, ec)) {
      files_.emplace_back(file, ReadAll(file));
    } else {
      created_files_.push_back(file);
    }
  }
  void KeepFolder(const fs::path& dir) {
    std::error_code ec;
    if (!fs::exists(dir, ec)) created_dir_ = dir;
  }
  void KeepStore(const std::string& location) {
    std::error_code ec;
    if (!IsStoreUrl(location) && !fs::exists(location, ec)) created_store_ = location;
  }
  // Scripts and folder; the store afterwards, once it is closed.
  void RestoreFiles() {
    std::error_code ec;
    for (const auto& [file, text] : files_) {
      try {
        WriteFileAtomically(file, text);
      } catch (const InputError&) {
        // Best effort on the way out of a failure that is being reported.
      }
    }
    for (const fs::path& f : created_files_) fs::remove(f, ec);
    if (!created_dir_.empty()) fs::remove_all(created_dir_, ec);
  }
  void RestoreStore() {
    std::error_code ec;
    if (created_store_.empty()) return;
    for (const char* suffix : {"", "-wal", "-shm"}) fs::remove(created_store_ + suffix, ec);
  }

 private:
  std::vector<std::pair<fs::path, std::string>> files_;
  std::vector<fs::path> created_files_;
  fs::path created_dir_;
  std::string created_store_;
};

}  // namespace

int RunSubmit(int argc, char** argv) {
  CLI::App app{"Run one `vo-bench run` as a cluster job array: N shard tasks, each into its own store, and a merge "
               "job after them that merges the shards into the run's --db and records which shards failed.",
               argv[0]};
  std::string scheduler, dir, job_name;
  std::size_t tasks = 0;
  std::vector<std::string> sbatch_args, merge_sbatch_args, run_arguments;
  app.add_option("--scheduler", scheduler, "the batch system: slurm")->required();
  // Slurm's MaxArraySize is at most 4000001.
  AddCount(app, "--tasks", tasks, "shard tasks in the job array (each runs --shard i/N)", 1, 4000000,
           "the largest job array Slurm allows")
      ->required();
  app.add_option("--sbatch-arg", sbatch_args,
                 "an #SBATCH option for the shard tasks, e.g. --sbatch-arg=--partition=gpu --sbatch-arg=--gres=gpu:1 "
                 "(repeatable)");
  app.add_option("--merge-sbatch-arg", merge_sbatch_args, "an #SBATCH option for the merge job (repeatable)");
  app.add_option("--dir", dir,
                 "folder for the batch scripts, shard stores and logs (default: next to a SQLite --db, X.db -> "
                 "X.slurm; ./vo-bench-slurm-DATABASE for a PostgreSQL one)");
  app.add_option("--job-name", job_name, "Slurm job name (default vo-bench-METHOD)");
  app.footer("After --: the arguments of `vo-bench run` (--dataset, --method, --db ...), as for a local run.");
  // Everything after the first "--" belongs to the run; CLI11 would end a
  // repeated option's values at it instead.
  int before_run = argc;
  for (int i = 1; i < argc; ++i) {
    if (std::string(argv[i]) == "--") {
      before_run = i;
      break;
    }
  }
  for (int i = before_run + 1; i < argc; ++i) run_arguments.emplace_back(argv[i]);
  if (const std::optional<int> exit = ParseArguments(app, before_run, argv)) return *exit;
  if (scheduler != "slurm") throw InputError("--scheduler " + scheduler + ": expected slurm");
  if (run_arguments.empty()) {
    throw InputError("no run arguments: expected `vo-bench submit ... -- --dataset D --method M [--db STORE] ...`");
  }
  for (const std::vector<std::string>* list : {&sbatch_args, &merge_sbatch_args}) {
    for (const std::string& a : *list) {
      if (a.empty() || a[0] != '-' || a.find('\n') != std::string::npos) {
        throw InputError("--sbatch-arg " + a + ": expected one sbatch option such as --partition=gpu");
      }
      for (const char* own : {"--array", "--dependency", "--output", "--chdir", "--job-name", "-a", "-d", "-o", "-D", "-J"}) {
        const std::string o = own;
        if (a == o || a.rfind(o + "=", 0) == 0 || (o.size() == 2 && a.rfind(o, 0) == 0)) {
          throw InputError("--sbatch-arg " + a + ": vo-bench submit sets " + o + " itself");
        }
      }
    }
  }

  // The run's own checks (manifest, dataset, protocol...), on this machine,
  // before anything is queued.
  std::vector<std::string> run_argv = {"vo-bench submit -- (run arguments)"};
  run_argv.insert(run_argv.end(), run_arguments.begin(), run_arguments.end());
  std::vector<char*> pointers;
  for (std::string& a : run_argv) pointers.push_back(a.data());
  RunInvocation run;
  if (const std::optional<int> exit = ParseRunInvocation(static_cast<int>(pointers.size()), pointers.data(), run)) {
    return *exit;
  }
  if (!run.shard.empty()) throw InputError("--shard " + run.shard + ": vo-bench submit gives every task its shard; remove it");
  if (run.options.resume) throw InputError("--resume: every task of a submission resumes its shard; remove it");
  if (run.log_given) throw InputError("--log " + run.log + ": every shard logs next to its store; remove it");
  if (store::HasPassword(run.db)) {
    throw InputError("--db " + store::MaskPassword(run.db) +
                     ": the batch scripts would keep this password; give the URL without it and put the password in "
                     "~/.pgpass or PGPASSWORD (sbatch passes the environment to the jobs)");
  }

  cluster::CheckSlurmClient();  // before anything is written

  cluster::SlurmSubmission s;
  s.vo_bench = fs::read_symlink("/proc/self/exe");
  s.target = IsStoreUrl(run.db) ? run.db : fs::absolute(run.db).string();
  s.directory = fs::absolute(dir.empty() ? cluster::DefaultSubmissionDirectory(s.target) : fs::path(dir));
  s.working_directory = fs::current_path();
  s.tasks = tasks;
  s.run_arguments = WithoutDb(run_arguments);
  s.sbatch_args = sbatch_args;
  s.merge_sbatch_args = merge_sbatch_args;
  s.environment = JobEnvironment(run.method);
  s.job_name = job_name.empty() ? "vo-bench-" + run.method.name : job_name;

  Undo undo;
  undo.KeepStore(s.target);
  undo.KeepFolder(s.directory);
  for (const char* f : {"shards.sbatch", "merge.sbatch", "submit.sh"}) undo.KeepFile(s.directory / f);
  cluster::SubmittedJobs jobs;
  std::int64_t id = 0;
  std::exception_ptr refused;
  {
    ResultsStore store(s.target);
    SubmissionRecord record;
    record.scheduler = scheduler;
    record.tasks = tasks;
    record.directory = s.directory.string();
    record.run_arguments = s.run_arguments;
    id = store.BeginSubmission(record);
    try {
      const cluster::SubmissionFiles files = cluster::WriteSlurmScripts(s, id);
      jobs = cluster::SubmitSlurm(files);
      store.SetSubmissionJobs(id, jobs.array_job, jobs.merge_job);
    } catch (...) {
      refused = std::current_exception();
      store.DeleteSubmission(id);
      undo.RestoreFiles();
    }
  }
  if (refused) {
    undo.RestoreStore();  // now that it is closed
    std::rethrow_exception(refused);
  }
  std::printf("submission %lld: Slurm job array %s (%zu shard tasks of %s on %s) and merge job %s after it\n",
              static_cast<long long>(id), jobs.array_job.c_str(), tasks, run.method.name.c_str(),
              run.options.dataset_root.c_str(), jobs.merge_job.c_str());
  std::printf("scripts, shard stores and logs in %s; results merged into %s\n", s.directory.c_str(),
              DescribeStoreLocation(s.target).c_str());
  std::printf("follow it: vo-bench status --db %s\n", cluster::ShellQuote(DescribeStoreLocation(s.target)).c_str());
  return kExitOk;
}

int RunStatus(int argc, char** argv) {
  CLI::App app{"What a results store holds and what its cluster submissions are doing: per shard pending, running, "
               "done or failed, with sequence counts.",
               argv[0]};
  std::string db = "vo-bench.db";
  bool all = false;
  app.add_option("--db", db, "results store: a SQLite file or a PostgreSQL URL")->capture_default_str();
  app.add_flag("--all", all, "every submission, not only the newest");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  if (!IsStoreUrl(db) && !fs::is_regular_file(db)) {
    throw InputError("--db " + DescribeStoreLocation(db) + ": no such results store");
  }
  ResultsStore store(db);
  std::vector<SubmissionRecord> submissions = store.Submissions();
  if (!all && submissions.size() > 1) submissions.erase(submissions.begin(), submissions.end() - 1);
  for (const SubmissionRecord& sub : submissions) {
    const auto queue = cluster::SlurmTaskStates(sub.array_job);
    const std::vector<cluster::ShardStatus> shards = cluster::ShardStatuses(sub, queue);
    std::map<std::string, std::size_t> counts;
    for (const cluster::ShardStatus& st : shards) ++counts[st.state];
    std::string summary;
    for (const char* state : {"pending", "running", "done", "failed"}) {
      summary += (summary.empty() ? "" : ", ") + std::to_string(counts[state]) + " " + state;
    }
    std::printf("submission %lld (%s): job array %s, merge job %s, submitted %s, %s; %s\n",
                static_cast<long long>(sub.id), sub.scheduler.c_str(),
                sub.array_job.empty() ? "-" : sub.array_job.c_str(), sub.merge_job.empty() ? "-" : sub.merge_job.c_str(),
                sub.submitted_at.c_str(), sub.merged_at.empty() ? "not merged yet" : ("merged " + sub.merged_at).c_str(),
                summary.c_str());
    std::printf("folder %s%s\n", sub.directory.c_str(),
                queue ? "" : " (squeue not available: states from the shard stores)");
    TextTable table({"shard", "state", "slurm", "stored", "of", "ok", "failed", "detail"});
    for (const cluster::ShardStatus& st : shards) {
      table.AddRow({std::to_string(st.shard) + "/" + std::to_string(sub.tasks), st.state,
                    st.scheduler_state.empty() ? "-" : st.scheduler_state, std::to_string(st.stored),
                    st.selected ? std::to_string(*st.selected) : "?", std::to_string(st.ok), std::to_string(st.failed),
                    st.detail});
    }
    std::printf("%s\n", table.Render().c_str());
  }
  const std::vector<RunRecord> runs = store.Runs();
  TextTable table({"run", "method", "dataset", "shard", "status", "stored", "of", "ok", "failed", "host", "started"});
  for (const RunRecord& r : runs) {
    std::size_t stored = 0, ok = 0;
    for (const SequenceRecord& s : store.Sequences(r.id)) {
      ++stored;
      ok += s.status == SequenceStatus::kOk ? 1 : 0;
    }
    const bool has_selected = r.options.is_object() && r.options.contains("selected") && r.options["selected"].is_number();
    table.AddRow({std::to_string(r.id), r.method, r.dataset, r.shard.empty() ? "-" : r.shard, r.status,
                  std::to_string(stored), has_selected ? std::to_string(r.options["selected"].get<std::size_t>()) : "?",
                  std::to_string(ok), std::to_string(stored - ok), r.host, r.started_at});
  }
  std::printf("%zu run(s) in %s\n%s", runs.size(), store.description().c_str(), runs.empty() ? "" : table.Render().c_str());
  return kExitOk;
}

}  // namespace vo::cli
