#pragma once

#include <string>
#include <vector>

namespace vo::cli {

// One `vo-bench <command>`: gets the arguments after the command name (argv[0]
// is "vo-bench <command>") and returns the process exit code. Commands throw
// InputError for bad input; the dispatcher prints it as one line.
struct Command {
  std::string name;
  std::string summary;
  int (*run)(int argc, char** argv);
};

int RunEval(int argc, char** argv);
int RunProtocols(int argc, char** argv);
int RunSimulateTrajectories(int argc, char** argv);
int RunRun(int argc, char** argv);
int RunMethods(int argc, char** argv);
int RunMerge(int argc, char** argv);
int RunDatasets(int argc, char** argv);
int RunConvert(int argc, char** argv);
int RunValidate(int argc, char** argv);
int RunSynth(int argc, char** argv);
int RunReport(int argc, char** argv);
int RunImport(int argc, char** argv);
int RunSubmit(int argc, char** argv);
int RunStatus(int argc, char** argv);
int RunTag(int argc, char** argv);

// Exit codes shared by every command.
inline constexpr int kExitOk = 0;
inline constexpr int kExitInputError = 1;
inline constexpr int kExitUsage = 2;

}  // namespace vo::cli
