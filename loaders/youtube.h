#pragma once

// OpenDV-YouTube driving clips (registry name "youtube"; OpenDriveLab/DriveAGI).
//
// The video list (`meta/OpenDV-YouTube.json`, a list of objects; or a CSV with
// the same lower-case column names and a header row) names every video: id,
// videoid, title, youtuber, link, duration, split (Train/Val), subset
// (Mini/Full), area, state, start_discard and end_discard (seconds), length.
// Clips are found under the dataset root (at most 4 folders deep) as either
//  - a frame folder `<root>/<...>/<videoid>/` of 9-digit frames
//    (000000000.jpg, ...) extracted by OpenDV's 10 Hz script, or
//  - a video `<root>/<...>/<videoid>.{mp4,webm,mkv,avi}`, sampled here the way
//    OpenDV's frame_extraction.py does: num_frames = int(10 * (floor(total /
//    fps) - start_discard - end_discard)), sample i = video frame
//    int(start_discard * fps) + round(i * fps / 10).
// A frame folder wins over a video of the same id (its frames are the ones
// OpenDV's language annotations refer to).
//
// Sequence id "<videoid>" or "<videoid>:<first>-<last>" (sample numbers,
// inclusive, the annotations' first/last frame). No GT, no intrinsics
// (provenance unknown), has_gt false. t_ns is nominal: round((start_discard +
// n / 10) * 1e9) for sample n, the approximate time in the video. Tags `area`
// and `state` come from the list with source kInferred: OpenDV labelled them
// with GPT (state refined by a human); "N/A" values give no tag.
//
// Pixels: a frame from a folder has its file as image_path; a sampled video
// frame has the virtual path "<absolute video path>#frame=<video frame
// index>". ReadFrameImage / FrameImageReader give the pixels of either, so the
// runner never needs to know which kind a clip is.
//
// Options: list=<path of the video list> (default: the first of
// <root>/meta/OpenDV-YouTube.json, <root>/OpenDV-YouTube.json and the same
// names with .csv).

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <vector>

#include <opencv2/core.hpp>
#include <opencv2/videoio.hpp>

#include "loaders/loader.h"

namespace vo {

// One row of the OpenDV-YouTube video list.
struct OpenDvVideo {
  std::size_t row = 0;        // 0-based position among the list's rows
  std::int64_t list_id = 0;   // "id" (0 when absent)
  std::string videoid;        // YouTube id: letters, digits, '-', '_'
  std::string title, youtuber, link, duration, subset, area, state;
  std::string split;          // "train" or "val" (the list's Train/Val, lower-cased)
  double start_discard = 90;  // seconds dropped at the start (OpenDV's default when N/A)
  double end_discard = 60;    // seconds dropped at the end
  std::int64_t length = 0;    // seconds ("length"; 0 when absent)
};

// Reads the list (.json, or .csv by extension; at most 256 MiB). Throws
// InputError "FILE: row R: ..." (JSON) or "FILE:LINE: row R: ..." (CSV) for a
// row that is not an object, lacks videoid or split, has a field of the wrong
// type, an unknown split, a negative or non-numeric discard, a videoid that is
// not a YouTube id, or repeats a videoid.
std::vector<OpenDvVideo> ReadOpenDvVideoList(const std::filesystem::path& path);

// The video frames OpenDV's extraction samples at 10 Hz. Throws InputError
// naming `origin` when fps or the frame count are unusable (fps outside
// (0, 1000], more than 48 h of video) or the discards leave no frame.
std::vector<std::int64_t> OpenDvSampleFrames(std::int64_t total_frames, double fps, double start_discard,
                                             double end_discard, const std::string& origin);

// "<video>#frame=<n>" and back.
std::string VideoFrameImagePath(const std::filesystem::path& video, std::int64_t frame);
struct VideoFrameRef {
  std::string video_path;
  std::int64_t frame = 0;
};
std::optional<VideoFrameRef> ParseVideoFrameImagePath(const std::string& image_path);

// Pixels of frames in order, keeping the last video open: consecutive samples
// of one video are decoded by reading forward (exact), a jump backwards or
// more than 300 frames ahead seeks (as exact as the container's index).
// Returns 8-bit BGR; throws InputError when the image or frame cannot be read.
class FrameImageReader {
 public:
  cv::Mat Read(const Frame& frame);

 private:
  std::string video_path_;
  cv::VideoCapture capture_;
  std::int64_t next_frame_ = 0;  // the frame the next read() returns
};

// One-off form of FrameImageReader::Read (opens the video each call).
cv::Mat ReadFrameImage(const Frame& frame);

class YouTubeLoader : public DatasetLoader {
 public:
  // Reads the list and finds the clips under `root`.
  YouTubeLoader(const std::filesystem::path& root, const LoaderOptions& options);

  std::string name() const override { return "youtube"; }
  const std::filesystem::path& root() const override { return root_; }
  // The listed videos that have a frame folder or video under the root, in list order.
  std::vector<SequenceInfo> ListSequences() const override;
  Sequence LoadSequence(const std::string& id) const override;

  const std::vector<OpenDvVideo>& videos() const { return videos_; }

 private:
  struct Clip {
    std::filesystem::path frames_dir;  // empty when only a video exists
    std::filesystem::path video;
  };
  std::filesystem::path root_;
  std::filesystem::path list_path_;
  std::vector<OpenDvVideo> videos_;
  std::map<std::string, std::size_t> by_id_;  // videoid -> index in videos_
  std::map<std::string, Clip> clips_;         // videoid -> where its frames are
};

bool DetectYouTube(const std::filesystem::path& root);
LoaderRegistration YouTubeRegistration();

}  // namespace vo
