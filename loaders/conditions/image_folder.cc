#include "loaders/conditions/image_folder.h"

#include <algorithm>
#include <cctype>
#include <string>
#include <vector>

#include "util/input_error.h"

namespace vo::conditions {
namespace {

namespace fs = std::filesystem;

bool IsImageName(const fs::path& path) {
  std::string ext = path.extension().string();
  for (char& c : ext) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
  return ext == ".jpg" || ext == ".jpeg" || ext == ".png";
}

// Digit runs compare by value, everything else byte by byte.
bool NaturalLess(const std::string& a, const std::string& b) {
  std::size_t i = 0, j = 0;
  while (i < a.size() && j < b.size()) {
    if (std::isdigit(static_cast<unsigned char>(a[i])) && std::isdigit(static_cast<unsigned char>(b[j]))) {
      std::size_t ei = i, ej = j;
      while (ei < a.size() && std::isdigit(static_cast<unsigned char>(a[ei]))) ++ei;
      while (ej < b.size() && std::isdigit(static_cast<unsigned char>(b[ej]))) ++ej;
      std::size_t si = i, sj = j;  // skip leading zeros, then the longer run is larger
      while (si + 1 < ei && a[si] == '0') ++si;
      while (sj + 1 < ej && b[sj] == '0') ++sj;
      if (ei - si != ej - sj) return ei - si < ej - sj;
      const int c = a.compare(si, ei - si, b, sj, ej - sj);
      if (c != 0) return c < 0;
      i = ei;
      j = ej;
    } else {
      if (a[i] != b[j]) return static_cast<unsigned char>(a[i]) < static_cast<unsigned char>(b[j]);
      ++i;
      ++j;
    }
  }
  return a.size() - i < b.size() - j;
}

std::vector<fs::path> Images(const fs::path& dir) {
  std::vector<fs::path> images;
  std::error_code ec;
  fs::directory_iterator it(dir, ec);
  if (ec) throw InputError(dir.string() + ": cannot list (" + ec.message() + "); expected a folder of images");
  for (; it != fs::directory_iterator(); it.increment(ec)) {
    if (ec) throw InputError(dir.string() + ": cannot list (" + ec.message() + ")");
    if (it->is_regular_file(ec) && IsImageName(it->path())) images.push_back(it->path());
  }
  std::sort(images.begin(), images.end(),
            [](const fs::path& a, const fs::path& b) { return NaturalLess(a.filename().string(), b.filename().string()); });
  return images;
}

}  // namespace

bool IsImageFolder(const fs::path& dir) {
  std::error_code ec;
  if (!fs::is_directory(dir, ec)) return false;
  for (fs::directory_iterator it(dir, ec); !ec && it != fs::directory_iterator(); it.increment(ec)) {
    if (it->is_regular_file(ec) && IsImageName(it->path())) return true;
  }
  return false;
}

Sequence ImageFolderSequence(const fs::path& dir) {
  const std::vector<fs::path> images = Images(dir);
  if (images.empty()) throw InputError(dir.string() + ": no .jpg, .jpeg or .png file; expected a folder of images");
  Sequence sequence;
  sequence.dataset = "images";
  std::error_code ec;
  const fs::path absolute = fs::weakly_canonical(fs::absolute(dir, ec), ec);
  sequence.id = absolute.filename().string();
  for (std::size_t i = 0; i < images.size(); ++i) {
    Frame frame;
    frame.index = static_cast<std::int64_t>(i);
    frame.image_path = fs::absolute(images[i]).lexically_normal().string();
    sequence.frames.push_back(std::move(frame));
  }
  return sequence;
}

}  // namespace vo::conditions
