#include "loaders/youtube.h"

#include "loaders/image_file.h"
#include "util/input_file.h"

#include <algorithm>
#include <cctype>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <set>
#include <sstream>

#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>

#include "loaders/kitti_odometry.h"
#include "util/input_error.h"

namespace vo {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

constexpr std::uintmax_t kMaxListBytes = 256u << 20;
constexpr int kMaxSearchDepth = 4;
constexpr double kSampleRateHz = 10.0;  // OpenDV's frame rate; its annotations assume it

const std::vector<std::string> kVideoExtensions = {".mp4", ".webm", ".mkv", ".avi"};
const std::vector<std::string> kFrameExtensions = {".jpg", ".jpeg", ".png"};

bool IsYouTubeId(const std::string& id) {
  if (id.empty() || id.size() > 64) return false;
  return std::all_of(id.begin(), id.end(), [](char c) {
    return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '-' || c == '_';
  });
}

std::optional<double> ParseNumber(const std::string& text) {
  const char* begin = text.data();
  const char* end = begin + text.size();
  while (begin != end && *begin == ' ') ++begin;
  while (end != begin && *(end - 1) == ' ') --end;
  double value = 0;
  const auto [ptr, ec] = std::from_chars(begin, end, value);
  if (ec != std::errc() || ptr != end || begin == end || !std::isfinite(value)) return std::nullopt;
  return value;
}

// RFC 4180 CSV: quoted fields may hold commas, "" and newlines. Each record
// keeps the line it starts on.
struct CsvRecord {
  std::size_t line = 0;
  std::vector<std::string> fields;
};

std::vector<CsvRecord> ParseCsv(const std::string& text, const std::string& path) {
  std::vector<CsvRecord> records;
  CsvRecord record;
  std::string field;
  bool quoted = false;
  bool field_started = false;
  std::size_t line = 1;
  record.line = 1;
  auto end_record = [&] {
    record.fields.push_back(std::move(field));
    field.clear();
    const bool blank = record.fields.size() == 1 && record.fields[0].empty();
    if (!blank) records.push_back(std::move(record));
    record = CsvRecord();
    field_started = false;
  };
  for (std::size_t i = 0; i < text.size(); ++i) {
    const char c = text[i];
    if (quoted) {
      if (c == '"' && i + 1 < text.size() && text[i + 1] == '"') {
        field.push_back('"');
        ++i;
      } else if (c == '"') {
        quoted = false;
      } else {
        if (c == '\n') ++line;
        field.push_back(c);
      }
    } else if (c == '"' && !field_started) {
      quoted = true;
      field_started = true;
    } else if (c == ',') {
      record.fields.push_back(std::move(field));
      field.clear();
      field_started = false;
    } else if (c == '\n' || c == '\r') {
      if (c == '\r' && i + 1 < text.size() && text[i + 1] == '\n') ++i;
      end_record();
      ++line;
      record.line = line;
    } else {
      field.push_back(c);
      field_started = true;
    }
  }
  if (quoted) throw InputError(path, record.line, "quoted field not closed; expected a closing '\"'");
  if (field_started || !record.fields.empty()) end_record();
  return records;
}

// Where a row's error is reported: "FILE: row R" (JSON) or "FILE:LINE: row R" (CSV).
struct RowOrigin {
  std::string path;
  std::size_t line = 0;  // 0 for JSON
  std::size_t row = 0;
  std::string videoid;
  [[noreturn]] void Fail(const std::string& message) const {
    std::string text = "row " + std::to_string(row);
    if (!videoid.empty()) text += " (videoid '" + videoid + "')";
    throw InputError(path, line, text + ": " + message);
  }
};

bool IsNotAvailable(const json& value) {
  return value.is_null() || (value.is_string() && (value.get<std::string>() == "N/A" || value.get<std::string>().empty()));
}

std::string StringField(const json& row, const char* key, const RowOrigin& origin, bool required) {
  const auto it = row.find(key);
  if (it == row.end() || it->is_null()) {
    if (required) origin.Fail(std::string("no '") + key + "' field; expected a string");
    return "";
  }
  if (!it->is_string()) origin.Fail(std::string("field '") + key + "' is " + it->dump() + "; expected a string");
  return it->get<std::string>();
}

// A number, or a numeric string (CSV cells, and lists exported as text).
std::optional<double> NumberField(const json& row, const char* key, const RowOrigin& origin, const char* expected) {
  const auto it = row.find(key);
  if (it == row.end() || IsNotAvailable(*it)) return std::nullopt;
  std::optional<double> value;
  if (it->is_number()) value = it->get<double>();
  if (it->is_string()) value = ParseNumber(it->get<std::string>());
  if (!value || !std::isfinite(*value)) {
    origin.Fail(std::string("field '") + key + "' is " + it->dump() + "; expected " + expected);
  }
  return value;
}

OpenDvVideo VideoFromRow(const json& row, RowOrigin origin) {
  if (!row.is_object()) origin.Fail("is " + row.dump().substr(0, 60) + "; expected an object with videoid, split, ...");
  OpenDvVideo video;
  video.row = origin.row;
  video.videoid = StringField(row, "videoid", origin, true);
  if (!IsYouTubeId(video.videoid)) {
    origin.Fail("videoid '" + video.videoid + "' is not a YouTube id; expected letters, digits, '-' and '_'");
  }
  origin.videoid = video.videoid;
  const std::string split = StringField(row, "split", origin, true);
  if (split == "Train" || split == "train") {
    video.split = "train";
  } else if (split == "Val" || split == "val") {
    video.split = "val";
  } else {
    origin.Fail("split '" + split + "'; expected Train or Val");
  }
  video.title = StringField(row, "title", origin, false);
  video.youtuber = StringField(row, "youtuber", origin, false);
  video.link = StringField(row, "link", origin, false);
  video.duration = StringField(row, "duration", origin, false);
  video.subset = StringField(row, "subset", origin, false);
  video.area = StringField(row, "area", origin, false);
  video.state = StringField(row, "state", origin, false);
  constexpr const char* kSeconds = "a number of seconds >= 0 (or N/A)";
  if (const auto v = NumberField(row, "start_discard", origin, kSeconds)) video.start_discard = *v;
  if (const auto v = NumberField(row, "end_discard", origin, kSeconds)) video.end_discard = *v;
  if (video.start_discard < 0) origin.Fail("start_discard " + std::to_string(video.start_discard) + "; expected >= 0");
  if (video.end_discard < 0) origin.Fail("end_discard " + std::to_string(video.end_discard) + "; expected >= 0");
  constexpr const char* kInteger = "an integer";
  auto integer = [&](const char* key) -> std::int64_t {
    const std::optional<double> v = NumberField(row, key, origin, kInteger);
    if (!v) return 0;
    if (*v != std::floor(*v) || std::abs(*v) > 1e15) {
      origin.Fail(std::string("field '") + key + "' is " + std::to_string(*v) + "; expected an integer");
    }
    return static_cast<std::int64_t>(*v);
  };
  video.list_id = integer("id");
  video.length = integer("length");
  return video;
}

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return text;
}

bool HasExtension(const fs::path& path, const std::vector<std::string>& extensions) {
  const std::string ext = Lower(path.extension().string());
  return std::find(extensions.begin(), extensions.end(), ext) != extensions.end();
}

// Width and height from a baseline/progressive JPEG's SOF marker, skipping
// segments by their lengths (bounded by the file size; no decoding).
ImageSize ReadJpegSize(const fs::path& path) {
  const ReadableFile file = ReadableFile::Open(path, "a JPEG image");
  std::uint64_t offset = 0;
  auto fail = [&](const std::string& what) -> ImageSize {
    throw InputError(path.string() + ": " + what + "; expected a JPEG image with a SOF marker");
  };
  auto byte = [&]() -> int {
    unsigned char c = 0;
    if (file.ReadSomeAt(offset, &c, 1) != 1) fail("ends before the frame header");
    ++offset;
    return c;
  };
  if (byte() != 0xFF || byte() != 0xD8) fail("no JPEG start marker");
  for (int segment = 0; segment < 100000; ++segment) {
    int marker = byte();
    if (marker != 0xFF) fail("bytes between segments");
    while (marker == 0xFF) marker = byte();
    if (marker == 0x01 || (marker >= 0xD0 && marker <= 0xD7)) continue;  // no length
    if (marker == 0xD9 || marker == 0xDA) fail("image data before a frame header");
    const int length = (byte() << 8) | byte();
    if (length < 2) fail("segment length " + std::to_string(length));
    const bool sof = marker >= 0xC0 && marker <= 0xCF && marker != 0xC4 && marker != 0xC8 && marker != 0xCC;
    if (sof) {
      byte();  // sample precision
      const int height = (byte() << 8) | byte();
      const int width = (byte() << 8) | byte();
      if (width == 0 || height == 0) fail("frame size " + std::to_string(width) + "x" + std::to_string(height));
      return {width, height};
    }
    offset += static_cast<std::uint64_t>(length - 2);
  }
  return fail("too many segments");
}

ImageSize ReadImageSize(const fs::path& path) {
  if (Lower(path.extension().string()) == ".png") return ReadPngSize(path);
  return ReadJpegSize(path);
}

std::vector<ConditionTag> YouTubeTags(const OpenDvVideo& video) {
  std::vector<ConditionTag> tags;
  if (!video.area.empty() && video.area != "N/A") {
    tags.push_back({"area", video.area, TagSource::kInferred,
                    "OpenDV-YouTube list field 'area' (\"Nation or Area (inferred by GPT)\")"});
  }
  if (!video.state.empty() && video.state != "N/A") {
    tags.push_back({"state", video.state, TagSource::kInferred,
                    "OpenDV-YouTube list field 'state' (\"State, Province, or City (inferred by GPT and refined by "
                    "human)\")"});
  }
  return tags;
}

// "<videoid>" or "<videoid>:<first>-<last>".
struct ClipId {
  std::string videoid;
  std::optional<std::pair<std::int64_t, std::int64_t>> range;
};

ClipId ParseClipId(const std::string& id) {
  ClipId clip;
  const std::size_t colon = id.find(':');
  clip.videoid = id.substr(0, colon);
  if (colon == std::string::npos) return clip;
  const std::string range = id.substr(colon + 1);
  const std::size_t dash = range.find('-');
  std::int64_t first = 0, last = 0;
  const char* r = range.data();
  const auto [p1, e1] = std::from_chars(r, r + (dash == std::string::npos ? range.size() : dash), first);
  const bool ok_first = dash != std::string::npos && e1 == std::errc() && p1 == r + dash;
  const auto [p2, e2] = ok_first ? std::from_chars(r + dash + 1, r + range.size(), last)
                                 : std::from_chars_result{r, std::errc::invalid_argument};
  if (!ok_first || e2 != std::errc() || p2 != r + range.size() || first < 0 || last < first) {
    throw InputError("youtube: sequence id '" + id + "'; expected <videoid> or <videoid>:<first>-<last> with 0 <= first <= last");
  }
  clip.range = std::make_pair(first, last);
  return clip;
}

}  // namespace

std::vector<OpenDvVideo> ReadOpenDvVideoList(const fs::path& path) {
  const std::string whole = ReadWholeFile(path, kMaxListBytes, "the OpenDV-YouTube video list");
  const std::string text(WithoutUtf8Bom(whole));
  std::vector<OpenDvVideo> videos;
  const std::string file = path.string();
  if (Lower(path.extension().string()) == ".csv") {
    const std::vector<CsvRecord> records = ParseCsv(text, file);
    if (records.empty()) throw InputError(file + ": empty; expected a header row and one row per video");
    const std::vector<std::string>& header = records.front().fields;
    for (std::size_t r = 1; r < records.size(); ++r) {
      const CsvRecord& record = records[r];
      RowOrigin origin{file, record.line, r - 1, ""};
      if (record.fields.size() != header.size()) {
        origin.Fail(std::to_string(record.fields.size()) + " fields; expected " + std::to_string(header.size()) +
                    " as in the header");
      }
      json row = json::object();
      for (std::size_t c = 0; c < header.size(); ++c) row[header[c]] = record.fields[c];
      videos.push_back(VideoFromRow(row, origin));
    }
  } else {
    json list;
    try {
      list = json::parse(text);
    } catch (const json::parse_error& e) {
      throw InputError(file + ": not JSON (byte " + std::to_string(e.byte) + "); expected a list of video objects");
    } catch (const json::exception& e) {
      // A number beyond a double (out_of_range 406) is no syntax error.
      throw InputError(file + ": not JSON (" + e.what() + "); expected a list of video objects");
    }
    if (!list.is_array()) throw InputError(file + ": top level is not a list; expected a list of video objects");
    videos.reserve(list.size());
    for (std::size_t r = 0; r < list.size(); ++r) videos.push_back(VideoFromRow(list[r], RowOrigin{file, 0, r, ""}));
  }
  std::map<std::string, std::size_t> seen;
  for (const OpenDvVideo& video : videos) {
    const auto [it, inserted] = seen.emplace(video.videoid, video.row);
    if (!inserted) {
      throw InputError(file + ": row " + std::to_string(video.row) + " (videoid '" + video.videoid +
                       "'): same videoid as row " + std::to_string(it->second) + "; expected each video once");
    }
  }
  return videos;
}

std::vector<std::int64_t> OpenDvSampleFrames(std::int64_t total_frames, double fps, double start_discard,
                                             double end_discard, const std::string& origin) {
  if (!(fps > 0 && fps <= 1000)) {
    throw InputError(origin + ": frame rate " + std::to_string(fps) + "; expected 0 < fps <= 1000");
  }
  if (total_frames <= 0 || static_cast<double>(total_frames) / fps > 48 * 3600.0) {
    throw InputError(origin + ": " + std::to_string(total_frames) + " frames at " + std::to_string(fps) +
                     " fps; expected 1 frame to 48 h of video");
  }
  // int(10 * (total_frames // fps - start_discard - end_discard)), as frame_extraction.py.
  const double seconds = std::floor(static_cast<double>(total_frames) / fps);
  const double count = kSampleRateHz * (seconds - start_discard - end_discard);
  if (count < 1) {
    throw InputError(origin + ": " + std::to_string(seconds) + " s of video; the list's discards (" +
                     std::to_string(start_discard) + " s + " + std::to_string(end_discard) +
                     " s) leave no frame; expected a longer video");
  }
  const auto num_frames = static_cast<std::int64_t>(count);
  const auto first = static_cast<std::int64_t>(start_discard * fps);
  std::vector<std::int64_t> frames;
  frames.reserve(static_cast<std::size_t>(num_frames));
  for (std::int64_t i = 0; i < num_frames; ++i) {
    // Python's round() is half to even; std::nearbyint in the default mode is too.
    const auto frame = first + static_cast<std::int64_t>(std::nearbyint(static_cast<double>(i) * fps / kSampleRateHz));
    if (frame >= total_frames) break;
    frames.push_back(frame);
  }
  return frames;
}

std::string VideoFrameImagePath(const fs::path& video, std::int64_t frame) {
  return video.string() + "#frame=" + std::to_string(frame);
}

std::optional<VideoFrameRef> ParseVideoFrameImagePath(const std::string& image_path) {
  const std::string marker = "#frame=";
  const std::size_t at = image_path.rfind(marker);
  if (at == std::string::npos || at == 0) return std::nullopt;
  VideoFrameRef ref;
  ref.video_path = image_path.substr(0, at);
  const char* begin = image_path.data() + at + marker.size();
  const char* end = image_path.data() + image_path.size();
  const auto [ptr, ec] = std::from_chars(begin, end, ref.frame);
  if (ec != std::errc() || ptr != end || begin == end || ref.frame < 0) return std::nullopt;
  return ref;
}

cv::Mat FrameImageReader::Read(const Frame& frame) {
  const std::optional<VideoFrameRef> ref = ParseVideoFrameImagePath(frame.image_path);
  if (!ref) {
    return DecodeImageFile(frame.image_path, cv::IMREAD_COLOR);
  }
  if (ref->video_path != video_path_ || !capture_.isOpened()) {
    capture_.release();
    video_path_.clear();
    // OpenCV's backends block on a FIFO: the file rule first.
    ReadableFile::Open(ref->video_path, "a video file");
    if (!capture_.open(ref->video_path)) {
      throw InputError(ref->video_path + ": OpenCV cannot open this video; expected a video its backends read");
    }
    video_path_ = ref->video_path;
    next_frame_ = 0;
  }
  constexpr std::int64_t kMaxForwardRead = 300;
  if (ref->frame < next_frame_ || ref->frame > next_frame_ + kMaxForwardRead) {
    capture_.set(cv::CAP_PROP_POS_FRAMES, static_cast<double>(ref->frame));
    next_frame_ = ref->frame;
  }
  while (next_frame_ < ref->frame) {
    if (!capture_.grab()) break;
    ++next_frame_;
  }
  cv::Mat image;
  if (next_frame_ != ref->frame || !capture_.read(image) || image.empty()) {
    video_path_.clear();
    capture_.release();
    throw InputError(frame.image_path + ": cannot decode video frame " + std::to_string(ref->frame) +
                     "; expected a frame inside the video");
  }
  ++next_frame_;
  return image;
}

cv::Mat ReadFrameImage(const Frame& frame) {
  FrameImageReader reader;
  return reader.Read(frame);
}

YouTubeLoader::YouTubeLoader(const fs::path& root, const LoaderOptions& options)
    : root_(fs::weakly_canonical(fs::absolute(root))) {
  for (const auto& [key, value] : options) {
    if (key == "list") {
      list_path_ = value;
    } else {
      throw InputError("youtube loader: unknown option '" + key + "'; expected list=<path of OpenDV-YouTube.json>");
    }
  }
  std::error_code ec;
  if (list_path_.empty()) {
    for (const char* candidate : {"meta/OpenDV-YouTube.json", "OpenDV-YouTube.json", "meta/OpenDV-YouTube.csv",
                                  "OpenDV-YouTube.csv"}) {
      if (fs::is_regular_file(root_ / candidate, ec)) {
        list_path_ = RequireInsideRoot(root_, root_ / candidate);  // list=PATH may be anywhere; the root's own may not
        break;
      }
    }
    if (list_path_.empty()) {
      throw InputError(root_.string() + ": no meta/OpenDV-YouTube.json; expected the video list there or list=<path>");
    }
  }
  videos_ = ReadOpenDvVideoList(list_path_);
  for (std::size_t i = 0; i < videos_.size(); ++i) by_id_.emplace(videos_[i].videoid, i);

  // One bounded walk: a folder named like a listed video is its frames (not
  // entered); a file named like one with a video extension is its video.
  fs::recursive_directory_iterator it(root_, fs::directory_options::skip_permission_denied, ec);
  if (ec) throw InputError(root_.string() + ": cannot list (" + ec.message() + "); expected a dataset root");
  for (; it != fs::recursive_directory_iterator(); it.increment(ec)) {
    if (ec) throw InputError(root_.string() + ": cannot list (" + ec.message() + ")");
    const fs::directory_entry& entry = *it;
    const bool is_dir = entry.is_directory(ec);
    const std::string stem = is_dir ? entry.path().filename().string() : entry.path().stem().string();
    const bool listed = by_id_.count(stem) > 0;
    if (is_dir) {
      if (listed) {
        clips_[stem].frames_dir = entry.path();
        it.disable_recursion_pending();
      } else if (it.depth() + 1 >= kMaxSearchDepth) {
        it.disable_recursion_pending();
      }
    } else if (listed && HasExtension(entry.path(), kVideoExtensions) && clips_[stem].video.empty()) {
      clips_[stem].video = entry.path();
    }
  }
}

std::vector<SequenceInfo> YouTubeLoader::ListSequences() const {
  std::vector<SequenceInfo> infos;
  for (const OpenDvVideo& video : videos_) {
    if (clips_.count(video.videoid) == 0) continue;
    SequenceInfo info;
    info.id = video.videoid;
    info.split = video.split;
    info.has_gt = false;
    info.tags = YouTubeTags(video);
    infos.push_back(std::move(info));
  }
  return infos;
}

Sequence YouTubeLoader::LoadSequence(const std::string& id) const {
  const ClipId clip_id = ParseClipId(id);
  const auto found = by_id_.find(clip_id.videoid);
  if (found == by_id_.end()) {
    throw InputError("youtube: unknown sequence '" + id + "'; expected a videoid of " + list_path_.string());
  }
  const OpenDvVideo& video = videos_[found->second];
  const auto clip = clips_.find(video.videoid);
  if (clip == clips_.end()) {
    throw InputError(root_.string() + ": no frame folder or video for '" + video.videoid + "'; expected <root>/.../" +
                     video.videoid + "/000000000.jpg or <root>/.../" + video.videoid + ".mp4");
  }
  auto in_range = [&](std::int64_t n) {
    return !clip_id.range || (n >= clip_id.range->first && n <= clip_id.range->second);
  };
  const auto start_ns = static_cast<std::int64_t>(std::llround(video.start_discard * 1e9));
  constexpr std::int64_t kSamplePeriodNs = 100'000'000;

  Sequence sequence;
  sequence.dataset = "youtube";
  sequence.id = id;
  sequence.split = video.split;
  sequence.has_gt = false;
  sequence.camera.provenance = CameraProvenance::kUnknown;
  sequence.tags = YouTubeTags(video);
  sequence.metadata = {{"source", "opendv"},     {"videoid", video.videoid},   {"list_id", video.list_id},
                       {"list_row", video.row},  {"title", video.title},       {"youtuber", video.youtuber},
                       {"link", video.link},     {"duration", video.duration}, {"subset", video.subset},
                       {"length_s", video.length}, {"start_discard_s", video.start_discard},
                       {"end_discard_s", video.end_discard}, {"timing", "nominal"},
                       {"time_reference", "start_discard + sample / 10 Hz, approximate video time"}};

  auto add_frame = [&](std::int64_t sample, std::string image_path) {
    Frame frame;
    frame.index = static_cast<std::int64_t>(sequence.frames.size());
    frame.t_ns = start_ns + sample * kSamplePeriodNs;
    frame.source_time = "sample " + std::to_string(sample);
    frame.image_path = std::move(image_path);
    sequence.frames.push_back(std::move(frame));
  };

  // Folders and files found by the walk may be symlinks: none may lead out of the root.
  auto inside_root = [&](const fs::path& p) {
    return ResolveInsideRoot(root_, p.lexically_relative(root_).string(), p.string());
  };
  if (!clip->second.frames_dir.empty()) {
    const fs::path dir = inside_root(clip->second.frames_dir);
    std::map<std::int64_t, fs::path> files;
    std::error_code ec;
    for (const fs::directory_entry& entry : fs::directory_iterator(dir, ec)) {
      const std::string name = entry.path().filename().string();
      if (!HasExtension(entry.path(), kFrameExtensions) || entry.path().stem().string().size() != 9) continue;
      const std::string stem = entry.path().stem().string();
      if (!std::all_of(stem.begin(), stem.end(), [](char c) { return c >= '0' && c <= '9'; })) continue;
      files.emplace(std::stoll(stem), entry.path());
    }
    if (ec) throw InputError(dir.string() + ": cannot list (" + ec.message() + ")");
    if (files.empty()) throw InputError(dir.string() + ": no frames; expected 9-digit frames (000000000.jpg, ...)");
    std::int64_t expected = files.begin()->first;
    const std::string extension = files.begin()->second.extension().string();
    for (const auto& [number, path] : files) {
      if (number != expected) {
        char name[32];
        std::snprintf(name, sizeof(name), "%09lld", static_cast<long long>(expected));
        throw InputError((dir / (name + extension)).string() + ": missing; expected frames " +
                         std::to_string(files.begin()->first) + " to " + std::to_string(files.rbegin()->first) +
                         " without gaps");
      }
      ++expected;
      if (in_range(number)) add_frame(number, inside_root(path).string());
    }
    if (sequence.frames.empty()) throw InputError(dir.string() + ": no frames in the range of '" + id + "'");
    const ImageSize size = ReadImageSize(sequence.frames.front().image_path);
    sequence.camera.width = size.width;
    sequence.camera.height = size.height;
    sequence.metadata["frames_dir"] = dir.string();
  } else {
    const fs::path path = inside_root(clip->second.video);
    ReadableFile::Open(path, "a video file");  // OpenCV's backends block on a FIFO: the file rule first
    cv::VideoCapture capture(path.string());
    if (!capture.isOpened()) {
      throw InputError(path.string() + ": OpenCV cannot open this video; expected a video its backends read");
    }
    const double fps = capture.get(cv::CAP_PROP_FPS);
    const double total = capture.get(cv::CAP_PROP_FRAME_COUNT);
    const auto total_frames = std::isfinite(total) && total > 0 && total < 1e12 ? static_cast<std::int64_t>(total) : 0;
    const std::vector<std::int64_t> frames =
        OpenDvSampleFrames(total_frames, fps, video.start_discard, video.end_discard, path.string());
    for (std::size_t i = 0; i < frames.size(); ++i) {
      const auto sample = static_cast<std::int64_t>(i);
      if (in_range(sample)) add_frame(sample, VideoFrameImagePath(path, frames[i]));
    }
    if (sequence.frames.empty()) throw InputError(path.string() + ": no frames in the range of '" + id + "'");
    sequence.camera.width = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH));
    sequence.camera.height = static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT));
    sequence.metadata["video"] = path.string();
    sequence.metadata["video_fps"] = fps;
    sequence.metadata["video_frames"] = total_frames;
  }
  return sequence;
}

bool DetectYouTube(const fs::path& root) {
  std::error_code ec;
  for (const char* candidate :
       {"meta/OpenDV-YouTube.json", "OpenDV-YouTube.json", "meta/OpenDV-YouTube.csv", "OpenDV-YouTube.csv"}) {
    if (fs::is_regular_file(root / candidate, ec)) return true;
  }
  return false;
}

LoaderRegistration YouTubeRegistration() {
  return {"youtube", "OpenDV-YouTube clips: video list JSON/CSV plus 10 Hz frame folders or video files",
          DetectYouTube,
          [](const fs::path& root, const LoaderOptions& options) -> std::unique_ptr<DatasetLoader> {
            return std::make_unique<YouTubeLoader>(root, options);
          }};
}

}  // namespace vo
