#pragma once

#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>

#include "benchmark/method_manifest.h"
#include "benchmark/runner.h"

namespace vo::cli {

// The arguments of `vo-bench run`, parsed and checked. Shared by `run` and
// `submit`, which checks a run's arguments on the submitting machine before
// it queues anything.
struct RunInvocation {
  RunOptions options;
  MethodManifest method;
  std::string db = "vo-bench.db";  // a SQLite file or a PostgreSQL URL
  std::string log;                 // the given --log, else the default
  bool log_given = false;
  std::string intrinsics;          // as given or defaulted from the manifest
  std::string shard;               // --shard as given, "" when absent
  // --trials K: K runs of the configuration with seeds seed, seed + 1, ...,
  // each seed also given to the method as its option "seed".
  std::size_t trials = 1;
};

// The method of trial `k` of a --trials run: its options with "seed" set to
// the trial's seed (the run's --seed + k), which RunOptions::seed also is.
void ApplyTrialSeed(RunInvocation& run, std::size_t k, std::uint32_t base_seed);

// Parses argv (argv[0] is "vo-bench run") into `out`: nullopt to go on,
// else the exit code (after --help or a usage error, printed by CLI11).
// Then finds the manifest, the dataset, the protocol...: throws InputError
// for anything wrong, before any work. Does not start the method.
std::optional<int> ParseRunInvocation(int argc, char** argv, RunInvocation& out);

}  // namespace vo::cli
