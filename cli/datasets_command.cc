// `vo-bench datasets list|info` and `vo-bench convert`: what a dataset holds,
// and the dataset in one plain layout other tools read (docs/datasets.md).

#include <cerrno>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <nlohmann/json.hpp>

#include "cli/arguments.h"
#include "cli/commands.h"
#include "cli/table.h"
#include "loaders/loader.h"
#include "loaders/plain.h"
#include "loaders/sequence_json.h"
#include "loaders/youtube.h"
#include "metrics/evaluation_json.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/input_file.h"
#include "util/output_file.h"
#include "util/terminal_text.h"
#include "metrics/trajectory_io.h"
#include "vo_bench/version.h"

namespace vo::cli {
namespace {

namespace fs = std::filesystem;

// Options every dataset command shares: which dataset and which sequences.
struct DatasetArgs {
  std::string path;
  std::string kind = "auto";
  std::vector<std::string> loader_options;
  std::vector<std::string> splits;
  std::vector<std::string> sequences;
  std::vector<std::string> tags;
};

void AddDatasetOptions(CLI::App& app, DatasetArgs& a) {
  app.add_option("path", a.path, "dataset root folder")->required();
  app.add_option("--kind", a.kind, "loader name (`vo-bench datasets list`), or auto to detect")->capture_default_str();
  app.add_option("--loader-option", a.loader_options, "loader option KEY=VALUE (repeatable), e.g. camera=image_2");
  app.add_option("--split", a.splits, "only sequences of this split (repeatable)");
  app.add_option("--sequence", a.sequences, "only this sequence id (repeatable)");
  app.add_option("--tag", a.tags, "only sequences with this tag KEY=VALUE (repeatable, all must match)");
}

struct OpenedDataset {
  std::unique_ptr<DatasetLoader> loader;
  std::vector<SequenceInfo> selected;
};

OpenedDataset Open(const DatasetArgs& a) {
  LoaderOptions options;
  for (const std::string& o : a.loader_options) {
    const auto [key, value] = SplitKeyValue(o, "--loader-option");
    options[key] = value;
  }
  SequenceSelection selection;
  selection.splits = a.splits;
  selection.ids = a.sequences;
  for (const std::string& t : a.tags) selection.tags.push_back(SplitKeyValue(t, "--tag"));
  OpenedDataset opened;
  opened.loader = OpenDataset(a.path, a.kind, options);
  const std::vector<SequenceInfo> all = opened.loader->ListSequences();
  const bool selects = !selection.ids.empty() || !selection.splits.empty() || !selection.tags.empty();
  opened.selected =
      selects ? SelectRequiredSequences(all, selection, a.path + " (" + opened.loader->name() + ")") : all;
  return opened;
}

std::string Fixed(double value, int decimals) {
  char buffer[64];
  std::snprintf(buffer, sizeof buffer, "%.*f", decimals, value);
  return buffer;
}

double DurationSeconds(const Sequence& s) {
  if (s.frames.size() < 2) return 0.0;
  return static_cast<double>(s.frames.back().t_ns - s.frames.front().t_ns) * 1e-9;
}

double PathLength(const Sequence& s) {
  const std::vector<double> d = PathDistances(s.GroundTruth());
  return d.empty() ? 0.0 : d.back();
}

std::string TagsText(const std::vector<ConditionTag>& tags) {
  std::string text;
  for (const ConditionTag& t : tags) text += (text.empty() ? "" : " ") + t.key + "=" + t.value;
  return text;
}

int RunList(int argc, char** argv) {
  std::string format = "table";
  CLI::App app{"List the registered dataset loaders (the names --kind takes).", argv[0]};
  app.add_option("--format", format, "output: table or json")->capture_default_str();
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  if (format == "json") {
    nlohmann::json j = nlohmann::json::array();
    for (const LoaderRegistration& r : LoaderRegistry()) j.push_back({{"name", r.name}, {"description", r.description}});
    std::printf("%s\n", DumpFiniteJson(j, 2).c_str());
    return kExitOk;
  }
  if (format != "table") throw OptionError("--format", format, ExpectedNames(format, {"table", "json"}));
  for (const LoaderRegistration& r : LoaderRegistry()) std::printf("%-12s %s\n", r.name.c_str(), r.description.c_str());
  return kExitOk;
}

int RunInfo(int argc, char** argv) {
  DatasetArgs a;
  std::string format = "table";
  CLI::App app{"Sequences of a dataset: frames, duration, GT path length, camera, tags.", argv[0]};
  AddDatasetOptions(app, a);
  app.add_option("--format", format, "output: table or json")->capture_default_str();
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  if (format != "table" && format != "json") throw OptionError("--format", format, ExpectedNames(format, {"table", "json"}));
  const OpenedDataset opened = Open(a);

  nlohmann::json sequences = nlohmann::json::array();
  TextTable table({"sequence", "split", "frames", "duration[s]", "GT length[m]", "camera", "fx", "provenance",
                   "cam height[m]", "tags"});
  std::size_t total_frames = 0, with_gt = 0;
  double total_duration = 0, total_length = 0;
  std::vector<std::string> notes;  // why a sequence has no frames
  for (const SequenceInfo& info : opened.selected) {
    const Sequence s = opened.loader->LoadSequence(info.id);
    const std::string no_frames = NoFramesReason(s);
    if (!no_frames.empty()) notes.push_back(s.id + ": 0 frames: " + no_frames);
    const double duration = DurationSeconds(s);
    const double length = s.has_gt ? PathLength(s) : 0.0;
    total_frames += s.frames.size();
    total_duration += duration;
    total_length += length;
    with_gt += s.has_gt ? 1 : 0;
    sequences.push_back({{"id", s.id},
                         {"split", s.split},
                         {"frames", s.frames.size()},
                         {"duration_s", duration},
                         {"has_gt", s.has_gt},
                         {"gt_path_length_m", s.has_gt ? nlohmann::json(length) : nlohmann::json(nullptr)},
                         {"camera", ToJson(s.camera)},
                         {"camera_height", ToJson(s.camera_height)},
                         {"tags", ToJson(s.tags)},
                         {"no_frames", no_frames.empty() ? nlohmann::json(nullptr) : nlohmann::json(no_frames)}});
    const std::string size =
        s.camera.width > 0 ? std::to_string(s.camera.width) + "x" + std::to_string(s.camera.height) : "n/a";
    table.AddRow({s.id, s.split, std::to_string(s.frames.size()), Fixed(duration, 3), s.has_gt ? Fixed(length, 3) : "n/a",
                  size, s.camera.has_intrinsics() ? Fixed(s.camera.fx, 2) : "n/a", ToString(s.camera.provenance),
                  s.camera_height ? Fixed(s.camera_height->metres, 3) : "n/a", TagsText(s.tags)});
  }
  if (format == "json") {
    const nlohmann::json j = {{"dataset", opened.loader->name()},
                              {"source_dataset", opened.loader->dataset()},
                              {"root", opened.loader->root().string()},
                              {"sequences", sequences},
                              {"totals",
                               {{"sequences", opened.selected.size()},
                                {"sequences_with_gt", with_gt},
                                {"frames", total_frames},
                                {"duration_s", total_duration},
                                {"gt_path_length_m", total_length}}}};
    std::printf("%s\n", DumpFiniteJson(j, 2).c_str());
    return kExitOk;
  }
  table.AddSeparator();
  table.AddRow({"total (" + std::to_string(opened.selected.size()) + ")", "", std::to_string(total_frames),
                Fixed(total_duration, 3), Fixed(total_length, 3), "", "", "", ""});
  const std::string name = opened.loader->name() == opened.loader->dataset()
                               ? opened.loader->name()
                               : opened.loader->name() + " (converted from " + opened.loader->dataset() + ")";
  std::printf("dataset %s at %s\n%s", EscapeControlCharacters(name).c_str(),
              EscapeControlCharacters(opened.loader->root().string()).c_str(), table.Render().c_str());
  for (const std::string& note : notes) std::printf("%s\n", EscapeControlCharacters(note).c_str());
  return kExitOk;
}

// Seconds since the first frame, exact from the integer nanoseconds.
std::string RelativeSeconds(std::int64_t ns) {
  const bool negative = ns < 0;
  const std::uint64_t magnitude = negative ? 0u - static_cast<std::uint64_t>(ns) : static_cast<std::uint64_t>(ns);
  char buffer[48];
  std::snprintf(buffer, sizeof buffer, "%s%" PRIu64 ".%09" PRIu64, negative ? "-" : "", magnitude / 1000000000u,
                magnitude % 1000000000u);
  return buffer;
}

void WriteTextFile(const fs::path& path, const std::string& text) { WriteFileAtomically(path, text); }

// Sequence ids become file names by this rule: every character outside
// [A-Za-z0-9_.-] becomes '_', and a leading '.' becomes '_' (no hidden files,
// no "." or ".."). Ids that collide after this are refused.
std::string SanitizedSequenceName(const std::string& id) {
  std::string name = id;
  for (char& c : name) {
    const bool keep = (c >= 'A' && c <= 'Z') || (c >= 'a' && c <= 'z') || (c >= '0' && c <= '9') || c == '_' ||
                      c == '.' || c == '-';
    if (!keep) c = '_';
  }
  if (name.empty()) return "_";
  if (name[0] == '.') name[0] = '_';
  return name;
}

}  // namespace

int RunDatasets(int argc, char** argv) {
  const std::string usage =
      "usage: vo-bench datasets list [--format table|json]\n"
      "       vo-bench datasets info PATH [--kind K] [--loader-option K=V ...] [--split S] [--sequence ID ...]\n"
      "                                   [--tag K=V ...] [--format table|json]\n";
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0) {
    std::FILE* out = argc < 2 ? stderr : stdout;
    std::fprintf(out, "vo-bench datasets: the dataset loaders, and what a dataset folder holds (read only).\n\n%s\n",
                 usage.c_str());
    std::fprintf(out,
                 "subcommands:\n"
                 "  list   the loaders: the names --kind takes and the layout each one detects\n"
                 "  info   one row per sequence: split, frames, duration, GT path length, image size, fx,\n"
                 "         intrinsics provenance, condition tags; why a sequence has no frames\n\n"
                 "loaders (detected in this order when --kind is auto):\n");
    for (const LoaderRegistration& r : LoaderRegistry()) std::fprintf(out, "  %-11s %s\n", r.name.c_str(), r.description.c_str());
    std::fprintf(out,
                 "\nexamples:\n"
                 "  vo-bench datasets info /data/kitti/odometry --sequence 00\n"
                 "  vo-bench datasets info /data/av2/sensor --split val --format json\n"
                 "  vo-bench datasets info ./vo-bench-sample --tag time_of_day=night\n\n"
                 "`vo-bench datasets info --help` lists every option. Related: `vo-bench convert` (the plain layout,\n"
                 "--poses-only for trajectories alone), `vo-bench validate` (checks), `vo-bench tag` (image-derived tags).\n");
    return argc < 2 ? kExitUsage : kExitOk;
  }
  std::string program = std::string(argv[0]) + " " + argv[1];
  std::vector<char*> args;
  args.push_back(program.data());
  for (int i = 2; i < argc; ++i) args.push_back(argv[i]);
  const int n = static_cast<int>(args.size());
  if (std::strcmp(argv[1], "list") == 0) return RunList(n, args.data());
  if (std::strcmp(argv[1], "info") == 0) return RunInfo(n, args.data());
  const std::string hint = DidYouMean(argv[1], {"list", "info"});
  std::fprintf(stderr, "vo-bench datasets: unknown subcommand '%s'%s\n%s", argv[1], hint.empty() ? "" : ("; " + hint).c_str(),
               usage.c_str());
  return kExitUsage;
}

namespace {

struct PlainLayoutCounts {
  std::size_t frames = 0;
  std::size_t without_frames = 0;  // sequences that have none (each said on stderr)
};

// Writes the plain layout of the selected sequences into `out` (the
// temporary folder of convert).
PlainLayoutCounts WritePlainLayout(const fs::path& out, const OpenedDataset& opened,
                                   const std::vector<std::string>& names, bool poses_only) {
  PlainLayoutCounts counts;
  std::error_code ec;
  std::vector<const char*> folders = {"poses", "times", "intrinsics"};
  if (!poses_only) folders.push_back("images");
  for (const char* sub : folders) {
    fs::create_directories(out / sub, ec);
    if (ec) throw InputError((out / sub).string() + ": cannot create (" + ec.message() + ")");
  }

  nlohmann::json manifest_sequences = nlohmann::json::array();
  for (std::size_t k = 0; k < opened.selected.size(); ++k) {
    const Sequence s = poses_only ? opened.loader->LoadPoses(opened.selected[k].id)
                                  : opened.loader->LoadSequence(opened.selected[k].id);
    const std::string& name = names[k];
    if (const std::string why = NoFramesReason(s); !why.empty()) {
      std::fprintf(stderr, "vo-bench convert: %s: 0 frames: %s\n", EscapeControlCharacters(s.id).c_str(),
                   EscapeControlCharacters(why).c_str());
      ++counts.without_frames;
    }
    nlohmann::json files = {{"times", "times/" + name + ".txt"}, {"intrinsics", "intrinsics/" + name + ".txt"}};
    counts.frames += s.frames.size();

    std::string times;
    nlohmann::json t_ns = nlohmann::json::array();
    nlohmann::json image_sources = nlohmann::json::array();
    const std::int64_t t0 = s.frames.empty() ? 0 : s.frames.front().t_ns;
    for (const Frame& f : s.frames) {
      times += RelativeSeconds(f.t_ns - t0) + "\n";
      t_ns.push_back(f.t_ns);
      image_sources.push_back(f.image_path);
    }
    WriteTextFile(out / "times" / (name + ".txt"), times);

    char intrinsics[256];
    std::snprintf(intrinsics, sizeof intrinsics, "%.17g %.17g %.17g %.17g %d %d\n", s.camera.fx, s.camera.fy,
                  s.camera.cx, s.camera.cy, s.camera.width, s.camera.height);
    WriteTextFile(out / "intrinsics" / (name + ".txt"), intrinsics);

    // GT: KITTI 12 columns re-based on frame 0 when every frame has a pose;
    // the 13-column form (frame index first) when some lack one.
    std::string poses_form = "none";
    if (s.has_gt) {
      Trajectory gt = RebasedOnFirstFrame(s.GroundTruth());
      const bool complete = gt.size() == s.frames.size();
      gt.t_ns.clear();
      if (complete) gt.frame_ids.clear();
      if (!gt.empty()) {
        WriteTrajectory(out / "poses" / (name + ".txt"), gt, TrajectoryFormat::kKitti);
        files["poses"] = "poses/" + name + ".txt";
        poses_form = complete ? "kitti12" : "kitti13";
      }
    }
    if (!files.contains("poses")) files["poses"] = nullptr;

    // Image links: absolute targets; a sampled video frame has no file to link.
    const fs::path image_dir = out / "images" / name;
    if (!poses_only) {
      fs::create_directories(image_dir, ec);
      if (ec) throw InputError(image_dir.string() + ": cannot create (" + ec.message() + ")");
    }
    const int digits = s.frames.size() > 1000000 ? 9 : 6;
    std::size_t links = 0;
    nlohmann::json link_names = nlohmann::json::array();
    for (std::size_t i = 0; i < s.frames.size(); ++i) {
      const Frame& f = s.frames[i];
      if (poses_only || f.image_path.empty() || ParseVideoFrameImagePath(f.image_path)) {
        link_names.push_back(nullptr);
        continue;
      }
      const fs::path target = fs::absolute(f.image_path);
      char number[32];
      std::snprintf(number, sizeof number, "%0*zu", digits, i);
      const std::string link_name = number + target.extension().string();
      fs::create_symlink(target, image_dir / link_name, ec);
      if (ec) throw InputError((image_dir / link_name).string() + ": cannot create link (" + ec.message() + ")");
      link_names.push_back(link_name);
      ++links;
    }
    files["images"] = poses_only ? nlohmann::json(nullptr) : nlohmann::json("images/" + name);

    nlohmann::json entry = {{"id", s.id},
                            {"name", name},
                            {"split", s.split},
                            {"frames", s.frames.size()},
                            {"has_gt", s.has_gt},
                            {"poses_form", poses_form},
                            {"camera", ToJson(s.camera)},
                            {"camera_height", ToJson(s.camera_height)},
                            {"tags", ToJson(s.tags)},
                            {"metadata", s.metadata},
                            {"files", files},
                            {"image_links", links},
                            {"image_files", link_names},
                            {"image_sources", image_sources},
                            {"t_ns", t_ns}};
    manifest_sequences.push_back(std::move(entry));
  }
  const nlohmann::json manifest = {{"format", kPlainFormat},
                                   {"format_version", kPlainFormatVersion},
                                   {"tool_version", kToolVersion},
                                   {"dataset", opened.loader->dataset()},
                                   // Absolute and resolved: the plain loader reads the image links
                                   // only when they resolve inside it.
                                   {"source_root", CanonicalRoot(opened.loader->image_root()).string()},
                                   {"poses_only", poses_only},
                                   {"conventions",
                                    {{"poses", "KITTI 3x4 row-major T_world_cam, OpenCV camera axes, re-based on frame 0"},
                                     {"times", "seconds since the first frame; absolute t_ns here"},
                                     {"intrinsics", "fx fy cx cy width height"}}},
                                   {"sequences", manifest_sequences}};
  WriteTextFile(out / kPlainManifest, DumpFiniteJson(manifest, 2) + "\n");
  return counts;
}

}  // namespace

int RunConvert(int argc, char** argv) {
  DatasetArgs a;
  std::string out_dir;
  CLI::App app{"Write a dataset in the plain layout (manifest.json, KITTI poses, times, intrinsics, image links)\n"
               "that evo, the KITTI devkit and the ZeroVO/XVO code read. See docs/datasets.md.",
               argv[0]};
  AddDatasetOptions(app, a);
  app.add_option("--out", out_dir, "output folder (created; must be empty if it exists)")->required();
  bool poses_only = false;
  app.add_flag("--poses-only", poses_only,
               "poses, times and intrinsics without image links: the ground-truth trajectories, also where the "
               "images are absent (an Argoverse 2 log without camera images: the camera's pose at every ego pose)");
  if (const std::optional<int> exit = ParseArguments(app, argc, argv)) return *exit;
  const OpenedDataset opened = Open(a);
  if (opened.selected.empty()) throw InputError(a.path + ": the dataset lists no sequence; nothing to convert");

  // File names first, so a collision is refused before anything is written.
  std::map<std::string, std::string> name_owner;  // sanitized name -> id
  std::vector<std::string> names;
  for (const SequenceInfo& info : opened.selected) {
    const std::string name = SanitizedSequenceName(info.id);
    const auto [it, inserted] = name_owner.emplace(name, info.id);
    if (!inserted) {
      throw InputError("sequence ids '" + it->second + "' and '" + info.id + "' both become the file name '" + name +
                       "'; expected ids that stay distinct after replacing characters outside [A-Za-z0-9_.-] with '_'");
    }
    names.push_back(name);
  }

  // Everything goes into a temporary folder beside --out, renamed onto it
  // when the last file is written: a failure (a full disk, a bad sequence)
  // leaves no partial folder to block the retry (util/output_file.h).
  const fs::path final_out = fs::absolute(out_dir);
  AtomicDirectory staging(final_out);
  PlainLayoutCounts counts;
  try {
    counts = WritePlainLayout(staging.path(), opened, names, poses_only);
  } catch (const InputError& e) {
    // The paths inside are temporary ones: name the file inside --out.
    std::string why = e.what();
    const std::string temporary = staging.path().string() + "/";
    if (why.rfind(temporary, 0) == 0) why.erase(0, temporary.size());
    const std::string repeated = " (nothing was written)";
    if (why.size() > repeated.size() && why.compare(why.size() - repeated.size(), repeated.size(), repeated) == 0) {
      why.resize(why.size() - repeated.size());
    }
    throw InputError(final_out.string() + ": nothing written: " + why);
  }
  staging.Commit();
  std::printf("wrote %zu sequences (%zu frames%s) of %s to %s%s\n", opened.selected.size(), counts.frames,
              poses_only ? ", poses only" : "", opened.loader->name().c_str(),
              EscapeControlCharacters(final_out.string()).c_str(),
              counts.without_frames > 0
                  ? ("; " + std::to_string(counts.without_frames) + " of them without frames (the reasons above)").c_str()
                  : "");
  return kExitOk;
}

}  // namespace vo::cli
