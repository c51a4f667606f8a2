#include "benchmark/results_import.h"

#include <algorithm>
#include <cerrno>
#include <cmath>
#include <cstdlib>
#include <functional>
#include <iterator>
#include <map>
#include <set>
#include <sstream>

#include "metrics/alignment.h"
#include "metrics/evaluation_json.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"
#include "util/input_file.h"
#include "util/utc_time.h"
#include "vo_bench/version.h"

namespace vo {
namespace {

namespace fs = std::filesystem;

// Published result files are small (KITTI's 11 sequences, a few thousand GTA clips).
constexpr std::uint64_t kMaxImportBytes = std::uint64_t{256} << 20;

std::string ReadFile(const fs::path& file) {
  return ReadWithinMemory(file.string(), [&] {
    return std::string(WithoutUtf8Bom(ReadWholeFile(file, kMaxImportBytes, "a results file")));
  });
}

// The range rule of every imported metric (MetricDefinition::max_value): a
// value no measurement can give (a negative error, an s_err above 1, 1e308)
// is refused with its metric and bound, never stored and ranked.
double CheckedMetric(const std::string& metric_name, double value, const std::function<void(const std::string&)>& fail) {
  const MetricDefinition* metric = FindMetric(metric_name);
  const std::string why = metric != nullptr ? MetricRangeViolation(*metric, value) : "";
  if (!why.empty()) fail("refused " + why);
  return value;
}

std::optional<double> ParseNumber(const std::string& text, const std::string& file, std::size_t line,
                                  const std::string& column) {
  std::string t = text;
  while (!t.empty() && (t.back() == ' ' || t.back() == '\t')) t.pop_back();
  const std::size_t start = t.find_first_not_of(" \t");
  if (start == std::string::npos) return std::nullopt;
  t = t.substr(start);
  if (t == "null" || t == "n/a") return std::nullopt;
  const auto fail = [&](const std::string& why) { throw InputError(file, line, "column " + column + ": " + why); };
  char* end = nullptr;
  errno = 0;
  const double v = std::strtod(t.c_str(), &end);
  if (end != t.c_str() + t.size() || t.empty()) {
    fail("'" + t + "' is not a number; expected a finite number, or an empty cell, null or n/a (undefined)");
  }
  // nan is not "undefined": it is a computation that failed, and a reader
  // cannot tell which. Only an empty cell, null or n/a say undefined.
  if (std::isnan(v)) fail("refused '" + t + "': expected a finite number, or an empty cell, null or n/a (undefined)");
  if (errno == ERANGE || !std::isfinite(v)) fail("refused '" + t + "': expected a finite number");
  return CheckedMetric(column, v, fail);
}

// RFC 4180 records: quoted fields may hold commas, quotes ("") and newlines.
// Each record carries the line it starts on.
std::vector<std::pair<std::size_t, std::vector<std::string>>> ParseCsv(const std::string& text, const std::string& file) {
  std::vector<std::pair<std::size_t, std::vector<std::string>>> records;
  std::vector<std::string> fields;
  std::string field;
  bool quoted = false, any = false;
  std::size_t line = 1, record_line = 1;
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"') {
        if (i + 1 < text.size() && text[i + 1] == '"') {
          field += '"';
          ++i;
        } else {
          quoted = false;
        }
      } else {
        if (c == '\n') ++line;
        field += c;
      }
      continue;
    }
    if (c == '"' && field.empty()) {
      quoted = true;
      any = true;
    } else if (c == ',') {
      fields.push_back(std::move(field));
      field.clear();
      any = true;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      if (any || !field.empty()) {
        fields.push_back(std::move(field));
        records.emplace_back(record_line, std::move(fields));
      }
      fields.clear();
      field.clear();
      any = false;
      ++line;
      record_line = line;
    } else {
      field += c;
      any = true;
    }
  }
  if (quoted) throw InputError(file, record_line, "a quoted field is not closed; expected a closing \"");
  if (any || !field.empty()) {
    fields.push_back(std::move(field));
    records.emplace_back(record_line, std::move(fields));
  }
  return records;
}

void CheckMethod(const std::string& found, const ImportOptions& options, const std::string& file, std::size_t line,
                 const std::string& where) {
  if (!found.empty() && found != options.method) {
    throw InputError(file, line, where + "method '" + found + "' differs from --method " + options.method +
                                     "; expected the same method (or an empty method)");
  }
}

// `vo-bench eval --format json` output: {"tool": "vo-bench", "protocol": {"id"},
// "alignment", "sequences": [{"sequence", "t_err", ..., "segments"}], "dataset"?}.
std::vector<ImportedSequence> ReadEvalJson(const nlohmann::json& j, const std::string& file,
                                           const ImportOptions& options) {
  if (!j["sequences"].is_array()) throw InputError(file + ": \"sequences\" is not an array; expected `vo-bench eval --format json` output");
  std::string dataset = options.dataset;
  if (dataset.empty() && j.contains("dataset") && j["dataset"].is_string()) dataset = j["dataset"].get<std::string>();
  if (dataset.empty()) {
    throw InputError(file + ": `vo-bench eval` output names no dataset; expected --dataset NAME (or eval --dataset NAME)");
  }
  std::string protocol;
  if (j.contains("protocol") && j["protocol"].is_object() && j["protocol"].contains("id") && j["protocol"]["id"].is_string()) {
    protocol = j["protocol"]["id"].get<std::string>();
  }
  std::vector<ImportedSequence> out;
  for (std::size_t i = 0; i < j["sequences"].size(); ++i) {
    const nlohmann::json& row = j["sequences"][i];
    const std::string where = file + ": sequences[" + std::to_string(i) + "]";
    if (!row.is_object() || !row.contains("sequence") || !row["sequence"].is_string()) {
      throw InputError(where + ": expected an object with a \"sequence\" string");
    }
    ImportedSequence s;
    s.dataset = dataset;
    s.sequence = row["sequence"].get<std::string>();
    // The file form (no aggregate) names a row by its estimate file; the
    // sequence is the GT file's, as `eval --db` stores it.
    if (j.contains("aggregate") && j["aggregate"].is_null() && row.contains("pairing") && row["pairing"].is_object() &&
        row["pairing"].contains("gt") && row["pairing"]["gt"].is_string()) {
      if (j["sequences"].size() > 1) {
        throw InputError(file + ": " + std::to_string(j["sequences"].size()) +
                         " estimates of one GT file (one sequence); expected the output of one estimate per method "
                         "(`vo-bench eval GT EST`)");
      }
      s.sequence = fs::path(row["pairing"]["gt"].get<std::string>()).stem().string();
    }
    s.protocol = protocol;
    for (const MetricDefinition* m : HeadlineMetrics()) {
      const std::string key(m->name);
      if (!row.contains(key)) throw InputError(where + ": no \"" + key + "\"; expected a number or null (undefined)");
      if (row[key].is_null()) continue;
      if (!row[key].is_number() || !std::isfinite(row[key].get<double>())) {
        throw InputError(where + "." + key + ": " + row[key].dump() + "; expected a finite number or null");
      }
      s.scores.*(m->field) = row[key].get<double>();
    }
    if (row.contains("alignment") && row["alignment"].is_string()) {
      const std::string alignment = row["alignment"].get<std::string>();
      if (!ParseAlignment(alignment)) {
        throw InputError(where + ".alignment: '" + alignment + "'; " + ExpectedNames(alignment, AlignmentNames()));
      }
      s.tags["__alignment"] = ToString(*ParseAlignment(alignment));
    }
    if (row.contains("segments") && row["segments"].is_number_unsigned()) s.segments = row["segments"].get<std::size_t>();
    if (row.contains("ape") && !row["ape"].is_null()) {
      s.ape = ApeFromJson(row["ape"], where + ".ape");
      s.scores.ape_rot = OptionalRmse(s.ape->rotation_deg);
    }
    if (row.contains("rpe") && !row["rpe"].is_null()) {
      s.rpe = RpeFromJson(row["rpe"], where + ".rpe");
      s.scores.rpe_trans = OptionalRmse(s.rpe->translation_m);
      s.scores.rpe_rot = OptionalRmse(s.rpe->rotation_deg);
    }
    out.push_back(std::move(s));
  }
  return out;
}

}  // namespace

std::optional<ImportFormat> ParseImportFormat(const std::string& name) {
  if (name == "csv") return ImportFormat::kCsv;
  if (name == "json") return ImportFormat::kJson;
  if (name == "zerovo") return ImportFormat::kZerovo;
  return std::nullopt;
}

std::string ZerovoDataset(const std::string& stem) {
  if (stem == "KITTI") return "kitti";
  if (stem == "NUSC_X" || stem == "NUSC") return "nuscenes";
  if (stem == "ARGO2_Stereo" || stem == "ARGO2") return "argoverse2";
  if (stem == "GTA") return "gta";
  return stem;
}

std::vector<ImportedSequence> ReadImportCsv(const fs::path& path, const ImportOptions& options) {
  const std::string file = path.string();
  const auto records = ParseCsv(ReadFile(path), file);
  if (records.empty()) throw InputError(file, 1, "empty file; expected a header: method,dataset,sequence,t_err,r_err,ate,s_err");
  std::map<std::string, std::size_t> column;
  const auto& header = records.front().second;
  for (std::size_t i = 0; i < header.size(); ++i) {
    std::string name = header[i];
    if (i == 0 && name.rfind("\xEF\xBB\xBF", 0) == 0) name = name.substr(3);  // UTF-8 BOM
    while (!name.empty() && name.back() == ' ') name.pop_back();
    while (!name.empty() && name.front() == ' ') name.erase(0, 1);
    if (!column.emplace(name, i).second) throw InputError(file, 1, "column '" + name + "' appears twice; expected each column once");
  }
  for (const char* required : {"sequence", "t_err", "r_err", "ate", "s_err"}) {
    if (!column.contains(required)) {
      throw InputError(file, 1, std::string("no '") + required +
                                    "' column; expected a header with sequence,t_err,r_err,ate,s_err (and optionally "
                                    "method, dataset, alignment, tag.KEY)");
    }
  }
  std::vector<ImportedSequence> out;
  for (std::size_t r = 1; r < records.size(); ++r) {
    // Named members, not a structured binding: clang 14 (the fuzz build's
    // compiler) cannot capture a binding in the lambda below.
    const std::size_t line = records[r].first;
    const std::vector<std::string>& fields = records[r].second;
    if (fields.size() != header.size()) {
      throw InputError(file, line, std::to_string(fields.size()) + " fields; expected " + std::to_string(header.size()) +
                                       " as in the header (quote a field that holds a comma)");
    }
    auto get = [&](const std::string& name) -> std::string {
      const auto it = column.find(name);
      return it == column.end() ? std::string() : fields[it->second];
    };
    ImportedSequence s;
    CheckMethod(get("method"), options, file, line, "");
    s.dataset = options.dataset.empty() ? get("dataset") : options.dataset;
    if (s.dataset.empty()) throw InputError(file, line, "no dataset; expected a dataset column or --dataset NAME");
    s.sequence = get("sequence");
    if (s.sequence.empty()) throw InputError(file, line, "empty sequence; expected a sequence id");
    for (const MetricDefinition* m : HeadlineMetrics()) {
      const std::string name(m->name);
      s.scores.*(m->field) = ParseNumber(get(name), file, line, name);
    }
    const std::string alignment = get("alignment");
    if (!alignment.empty()) {
      if (!ParseAlignment(alignment)) {
        throw InputError(file, line, "alignment '" + alignment + "'; expected none, scale, per-frame-scale, se3 or sim3");
      }
      s.tags["__alignment"] = alignment;
    }
    for (const auto& [name, index] : column) {
      if (name.rfind("tag.", 0) == 0 && !fields[index].empty()) s.tags[name.substr(4)] = fields[index];
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<ImportedSequence> ReadImportJson(const fs::path& path, const ImportOptions& options) {
  const std::string file = path.string();
  nlohmann::json j;
  try {
    j = nlohmann::json::parse(ReadFile(path));
  } catch (const nlohmann::json::exception& e) {
    throw InputError(file + ": not valid JSON (" + e.what() + "); expected an array of result objects");
  }
  if (j.is_object() && j.value("tool", "") == "vo-bench" && j.contains("sequences")) return ReadEvalJson(j, file, options);
  if (j.is_object() && j.contains("rows")) j = j["rows"];
  if (!j.is_array()) throw InputError(file + ": top level is not an array; expected [{\"sequence\": ..., \"t_err\": ...}, ...] or {\"rows\": [...]}");
  std::vector<ImportedSequence> out;
  for (std::size_t i = 0; i < j.size(); ++i) {
    const nlohmann::json& row = j[i];
    const std::string where = file + ": [" + std::to_string(i) + "]";
    if (!row.is_object()) throw InputError(where + ": not an object; expected {\"sequence\": ..., \"t_err\": ...}");
    auto text = [&](const char* key) -> std::string {
      if (!row.contains(key) || row[key].is_null()) return "";
      if (!row[key].is_string()) throw InputError(where + "." + key + ": not a string; expected a string");
      return row[key].get<std::string>();
    };
    auto number = [&](const std::string& key) -> std::optional<double> {
      if (!row.contains(key)) throw InputError(where + ": no \"" + key + "\"; expected a number or null (undefined)");
      if (row[key].is_null()) return std::nullopt;
      if (!row[key].is_number()) throw InputError(where + "." + key + ": " + row[key].dump() + "; expected a number or null");
      const double v = row[key].get<double>();
      if (!std::isfinite(v)) throw InputError(where + "." + key + ": not finite; expected a finite number or null");
      return CheckedMetric(key, v, [&](const std::string& why) { throw InputError(where + "." + key + ": " + why); });
    };
    ImportedSequence s;
    const std::string method = text("method");
    if (!method.empty() && method != options.method) {
      throw InputError(where + ".method: '" + method + "' differs from --method " + options.method +
                       "; expected the same method (or none)");
    }
    s.dataset = options.dataset.empty() ? text("dataset") : options.dataset;
    if (s.dataset.empty()) throw InputError(where + ": no \"dataset\"; expected a dataset key or --dataset NAME");
    if (row.contains("sequence") && row["sequence"].is_number_integer()) {
      s.sequence = row["sequence"].dump();
    } else {
      s.sequence = text("sequence");
    }
    if (s.sequence.empty()) throw InputError(where + ": no \"sequence\"; expected a sequence id");
    for (const MetricDefinition* m : HeadlineMetrics()) s.scores.*(m->field) = number(std::string(m->name));
    const std::string alignment = text("alignment");
    if (!alignment.empty()) {
      if (!ParseAlignment(alignment)) {
        throw InputError(where + ".alignment: '" + alignment + "'; expected none, scale, per-frame-scale, se3 or sim3");
      }
      s.tags["__alignment"] = alignment;
    }
    if (row.contains("tags")) {
      if (!row["tags"].is_object()) throw InputError(where + ".tags: not an object; expected {\"key\": \"value\"}");
      for (const auto& [k, v] : row["tags"].items()) s.tags[k] = v.is_string() ? v.get<std::string>() : v.dump();
    }
    out.push_back(std::move(s));
  }
  return out;
}

std::vector<ImportedSequence> ReadImportZerovo(const fs::path& path, const ImportOptions& options) {
  std::vector<fs::path> files;
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    for (const auto& entry : fs::directory_iterator(path)) {
      if (entry.is_regular_file() && entry.path().extension() == ".json") files.push_back(entry.path());
    }
    std::sort(files.begin(), files.end());
    if (files.empty()) throw InputError(path.string() + ": no .json files; expected per-dataset result files (KITTI.json, NUSC_X.json...)");
    if (!options.dataset.empty()) {
      throw InputError(path.string() + ": --dataset names one dataset but this folder holds " + std::to_string(files.size()) +
                       " files; the file names give the datasets");
    }
  } else if (fs::is_regular_file(path, ec)) {
    files.push_back(path);
  } else {
    throw InputError(path.string() + ": no such file or folder");
  }
  std::vector<ImportedSequence> out;
  for (const fs::path& f : files) {
    const std::string file = f.string();
    const std::string dataset = options.dataset.empty() ? ZerovoDataset(f.stem().string()) : options.dataset;
    nlohmann::json j;
    try {
      j = nlohmann::json::parse(ReadFile(f));
    } catch (const nlohmann::json::exception& e) {
      throw InputError(file + ": not valid JSON (" + e.what() + "); expected {\"000\": {\"<seq>\": [t_err, r_err, ATE, s_err]}}");
    }
    if (!j.is_object() || j.empty()) throw InputError(file + ": expected {\"000\": {\"<seq>\": [t_err, r_err, ATE, s_err]}}");
    std::set<std::string> seen;
    for (const auto& [epoch, sequences] : j.items()) {
      if (!sequences.is_object()) {
        throw InputError(file + ": \"" + epoch + "\": not an object; expected {\"<seq>\": [t_err, r_err, ATE, s_err]}");
      }
      for (const auto& [seq, values] : sequences.items()) {
        const std::string where = file + ": \"" + epoch + "\".\"" + seq + "\"";
        if (!values.is_array() || values.size() != 4) {
          throw InputError(where + ": " + values.dump() + "; expected [t_err %, r_err deg/100m, ATE m, s_err]");
        }
        for (const auto& v : values) {
          if (!v.is_number() || !std::isfinite(v.get<double>())) {
            throw InputError(where + ": " + v.dump() + " is not a finite number; expected 4 numbers");
          }
        }
        if (!seen.insert(seq).second) throw InputError(where + ": sequence appears twice; expected each once");
        ImportedSequence s;
        s.dataset = dataset;
        s.sequence = seq;
        static const char* const kColumns[] = {"t_err", "r_err", "ate", "s_err"};
        for (std::size_t k = 0; k < 4; ++k) {
          CheckedMetric(kColumns[k], values[k].get<double>(),
                        [&](const std::string& why) { throw InputError(where + "[" + std::to_string(k) + "]: " + why); });
        }
        // A 0 t_err is the reference code's "no segment of 100 m or more".
        if (values[0].get<double>() != 0.0) {
          s.scores.t_err = values[0].get<double>();
          s.scores.r_err = values[1].get<double>();
        }
        s.scores.ate = values[2].get<double>();
        s.scores.s_err = values[3].get<double>();
        out.push_back(std::move(s));
      }
    }
  }
  return out;
}

void CheckImported(const std::vector<ImportedSequence>& sequences, const std::string& source) {
  std::map<std::string, std::set<std::string>> ids, alignments;
  for (const ImportedSequence& s : sequences) {
    if (!ids[s.dataset].insert(s.sequence).second) {
      throw InputError(source + ": sequence " + s.sequence + " of " + s.dataset + " appears twice; expected each once");
    }
    if (s.tags.contains("__alignment")) alignments[s.dataset].insert(s.tags["__alignment"].get<std::string>());
  }
  // One alignment per dataset (a dataset mean over mixed alignments means nothing).
  for (const auto& [dataset, used] : alignments) {
    if (used.size() > 1) {
      throw InputError(source + ": dataset " + dataset + " mixes alignments (" + *used.begin() + ", " +
                       *std::next(used.begin()) + "); expected one alignment per dataset");
    }
  }
}

ImportSummary StoreImported(ResultsStore& store, const std::vector<ImportedSequence>& sequences,
                            const ImportOptions& options, const std::string& format, const std::string& source) {
  CheckImported(sequences, source);
  ImportSummary summary;
  for (const ImportedSequence& s : sequences) {
    if (std::find(summary.datasets.begin(), summary.datasets.end(), s.dataset) == summary.datasets.end()) {
      summary.datasets.push_back(s.dataset);
    }
  }
  const std::string now = UtcTimestamp();
  for (const std::string& dataset : summary.datasets) {
    std::string alignment = "none", protocol;
    std::set<std::string> ids;
    for (const ImportedSequence& s : sequences) {
      if (s.dataset == dataset) ids.insert(s.sequence);
      if (s.dataset == dataset && s.tags.contains("__alignment")) alignment = s.tags["__alignment"].get<std::string>();
      if (s.dataset == dataset && !s.protocol.empty()) protocol = s.protocol;
    }
    RunRecord run;
    run.method = options.method;
    run.method_kind = "imported";
    run.translation_scale = "unknown";
    run.dataset = dataset;
    run.dataset_root = source;
    run.protocol = format == "zerovo" ? "zerovo/v1 (as published)" : !protocol.empty() ? protocol : "external";
    run.alignment = alignment;
    run.intrinsics = "unknown";
    run.options = {{"format", format}, {"source", source}, {"selected", ids.size()}};
    run.config_key = "import:" + format + ":" + options.method + ":" + dataset + ":" + source;
    run.tool_version = kToolVersion;
    run.host = "import";
    run.started_at = now;
    run.status = "running";
    const std::int64_t id = store.BeginRun(run);
    for (const ImportedSequence& s : sequences) {
      if (s.dataset != dataset) continue;
      SequenceRecord r;
      r.run_id = id;
      r.sequence_id = s.sequence;
      r.status = SequenceStatus::kOk;
      r.tags = s.tags;
      r.tags.erase("__alignment");
      r.alignment = alignment;
      r.privileged = IsPrivileged(ParseAlignment(alignment).value_or(Alignment::kNone));
      r.scores = s.scores;
      r.ape = s.ape;
      r.rpe = s.rpe;
      r.metadata = {{"imported_from", source}};
      // The segment count, where the file gives it (a report shows none otherwise).
      if (s.segments) {
        r.segments = *s.segments;
        r.metadata["segments_known"] = true;
      }
      store.RecordSequence(r, {}, Trajectory{}, Trajectory{});
      ++summary.sequences;
    }
    store.FinishRun(id, "finished");
    summary.run_ids.push_back(id);
  }
  return summary;
}

}  // namespace vo

namespace vo {

std::int64_t StoreEvaluations(ResultsStore& store, const EvaluationRun& e, const std::vector<EvaluatedSequence>& sequences) {
  if (e.method.empty()) throw OptionError("--method", "", "expected the method name to store the results under");
  if (e.dataset.empty()) throw OptionError("--dataset", "", "expected a dataset name");
  if (e.protocol == nullptr || sequences.empty()) throw InputError(e.source + ": nothing scored to store");
  std::set<std::string> ids;
  for (const EvaluatedSequence& s : sequences) {
    if (!ids.insert(s.sequence).second) {
      throw InputError(e.source + ": sequence " + s.sequence + " appears twice; expected one estimate per sequence");
    }
  }
  const Alignment alignment = sequences.front().evaluation.alignment;
  RunRecord run;
  run.method = e.method;
  run.method_kind = "eval";
  run.translation_scale = "unknown";
  run.dataset = e.dataset;
  run.dataset_root = e.source;
  run.protocol = e.protocol->Id();
  run.alignment = ToString(alignment);
  run.intrinsics = "unknown";
  run.options = e.options;
  run.options["selected"] = sequences.size();
  run.options["source"] = e.source;
  run.config_key = "eval:" + e.method + ":" + e.dataset + ":" + e.source + ":" + run.protocol + ":" + e.options.dump();
  run.tool_version = kToolVersion;
  run.host = "eval";
  run.started_at = UtcTimestamp();
  run.status = "running";
  const std::int64_t id = store.BeginRun(run);
  for (const EvaluatedSequence& s : sequences) {
    const SequenceEvaluation& ev = s.evaluation;
    SequenceRecord r;
    r.run_id = id;
    r.sequence_id = s.sequence;
    r.status = SequenceStatus::kOk;
    r.frames = ev.frames;
    r.scores = ev.scores;
    r.ape = ev.ape;
    r.rpe = ev.rpe;
    r.segments = ev.segments;
    r.alignment = ToString(ev.alignment);
    r.privileged = ev.privileged;
    r.metadata = {{"scored_by", "vo-bench eval"}, {"source", e.source}};
    store.RecordSequence(r, ev.segment_errors, s.gt, s.estimate);
  }
  store.FinishRun(id, "finished");
  return id;
}

}  // namespace vo
