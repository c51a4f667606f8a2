#pragma once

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
};

// Parses argv (argv[0] is "vo-bench run") into `out`: nullopt to go on,
// else the exit code (after --help or a usage error, printed by CLI11).
// Then finds the manifest, the dataset, the protocol...: throws InputError
// for anything wrong, before any work. Does not start the method.
std::optional<int> ParseRunInvocation(int argc, char** argv, RunInvocation& out);

}  // namespace vo::cli
