#pragma once

// Cache of the condition measures of each sequence, so that tags are
// computed once (by `vo-bench tag`, or by `run`/`validate --infer-tags`) and
// read back cheaply by every later command.
//
// The cache never goes inside the dataset: tagging never changes a
// dataset's files. It lives in the user's cache folder, where the nuScenes
// index goes when its tables folder is not writable:
//   <cache root>/condition-tags/<loader>-<root name>-<hash of root and loader options>/
//     <sequence file name>-<hash of the sequence id>.json
// <cache root> is --cache-dir, else $XDG_CACHE_HOME/vo-bench, else
// ~/.cache/vo-bench. Each file records the tagger version and, per frame,
// the image path, its size and modification time and the raw measures; a
// file whose tagger version or any image differs is stale and ignored, and
// the tags are recomputed from the raw measures on reading, so they always
// follow the thresholds of the running version.

#include <filesystem>
#include <optional>
#include <string>

#include "loaders/conditions/sequence_tagger.h"
#include "loaders/loader.h"

namespace vo::conditions {

// The folder of one dataset's cached tags under `cache_root` (empty: the
// default root above; empty result when no default exists: no HOME).
std::filesystem::path TagCacheDir(const std::filesystem::path& cache_root, const std::string& loader_name,
                                  const std::filesystem::path& dataset_root, const LoaderOptions& options);

std::filesystem::path TagCacheFile(const std::filesystem::path& dir, const std::string& sequence_id);

// The cached conditions of a sequence, or nullopt when there is no valid
// entry (`why` says: missing, stale, or which frame's image changed).
// Throws InputError naming the file and the frame for a file that is not a
// cache entry this version can read (corrupt JSON, a measure missing).
std::optional<SequenceConditions> ReadTagCache(const std::filesystem::path& dir, const std::string& sequence_id,
                                               std::string* why = nullptr);

// Writes atomically (a temporary file renamed over the entry), so readers
// in other processes see the old entry or the new one. Throws InputError
// naming the file when it cannot be written. Sequences with unreadable
// frames are not cached (fixing the image must not need a --recompute).
void WriteTagCache(const std::filesystem::path& dir, const SequenceConditions& conditions);

// True when the entry covers exactly the sequence's frames (same indices and
// images, in order): a loader that now lists other frames makes it stale.
bool SameFrames(const SequenceConditions& conditions, const Sequence& sequence);

}  // namespace vo::conditions
