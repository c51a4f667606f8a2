#pragma once

// A plain folder of images taken as one sequence, for `vo-bench tag` on
// photos that no dataset loader lists (a folder of dashcam stills, the
// condition fixtures): the JPEG and PNG files directly in the folder, in
// natural name order (frame2 before frame10), indices 0, 1, ...; no stamps,
// no camera, no tags.

#include <filesystem>

#include "loaders/sequence.h"

namespace vo::conditions {

// True when `dir` holds at least one .jpg, .jpeg or .png file (any case).
bool IsImageFolder(const std::filesystem::path& dir);

// dataset "images", id = the folder's name. Throws InputError when the
// folder cannot be listed or holds no image.
Sequence ImageFolderSequence(const std::filesystem::path& dir);

}  // namespace vo::conditions
