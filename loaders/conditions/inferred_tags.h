#pragma once

// How the tags inferred from a sequence's frames meet the dataset's own:
// they are added after the dataset's tags (a dataset label and an inferred
// value of the same key are both kept; the first of a key, the dataset's,
// is the one Sequence::Tag and a run's stored tags give), and the two are
// compared so that `vo-bench validate` can warn when they disagree.

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include "loaders/conditions/sequence_tagger.h"
#include "loaders/frame_tags.h"
#include "loaders/loader.h"

namespace vo::conditions {

// What a command does about inferred tags (docs/conditions.md, "Cost"):
// kCached (the default of run and validate) reads the cache and computes
// nothing; kCompute also tags sequences the cache does not hold and stores
// them; kOff ignores inferred tags.
enum class InferredTagsMode { kOff, kCached, kCompute };

// Throws InputError for any other text; accepts off, cached, compute.
InferredTagsMode ParseInferredTagsMode(const std::string& text);
std::string ToString(InferredTagsMode mode);

// The conditions of `sequence`: the cache entry in `cache_dir` when it
// covers the sequence's frames, else (kCompute) tagged now and cached (when
// cache_dir is not empty). nullopt for kOff, and for kCached without a valid
// entry; `note` then says why.
std::optional<SequenceConditions> ConditionsFor(const Sequence& sequence, InferredTagsMode mode,
                                                const std::filesystem::path& cache_dir, std::string* note = nullptr);

// Appends the per-sequence summaries as tags with source kInferred, and the
// shares to metadata["inferred_conditions"] ({tagger, frames, shares}).
void AddInferredTags(Sequence& sequence, const SequenceConditions& conditions);
void AddInferredTags(SequenceInfo& info, const SequenceConditions& conditions);

// Every frame's decided tags as runs (loaders/frame_tags.h), the form a run
// stores them in for frame-level breakdowns: keys in InferredTagKeys(), a
// frame that could not decide a key (or could not be read) in no run of it.
FrameTags ToFrameTags(const SequenceConditions& conditions);

// One place where a dataset label and the frames do not agree, or where a
// label's value is outside the vocabulary so that it cannot be compared (a
// tag vocabulary clash).
struct LabelCheck {
  std::string key;      // the dataset label's key
  std::string message;  // names the sequence, the label, its source and the measured shares
  bool clash = false;
};

// The rules, one table (docs/conditions.md, "Labels and inferred tags"):
// time_of_day day vs a night majority and night vs a day majority (dawn and
// dusk are twilight: no check); weather fog vs a visibility=clear majority
// and clear vs a fog majority; lens clean vs a raindrops/dirt majority,
// raindrops/dirt/corrupted vs a clean majority, raindrops vs a dirt
// majority and back; lighting strong_light/low_sun with no glare frame at
// all, lighting normal with a glare majority. A majority is more than half
// of the frames that decided the key.
std::vector<LabelCheck> CompareWithLabels(const std::vector<ConditionTag>& labels,
                                          const SequenceConditions& conditions);

}  // namespace vo::conditions
