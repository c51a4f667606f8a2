#include "benchmark/backends/shared_library_backend.h"

#include <dlfcn.h>

#include <cmath>
#include <cstring>

#include "benchmark/backends/plugin_abi.h"
#include "util/input_error.h"

namespace vo {
namespace {

// dlclose on the last owner; the handle made from the table is destroyed first.
struct LibraryHandle {
  void* handle = nullptr;
  ~LibraryHandle() {
    if (handle != nullptr) dlclose(handle);
  }
};

std::string DlError() {
  const char* message = dlerror();
  return message != nullptr ? message : "unknown dlopen error";
}

class SharedLibraryBackend : public Backend {
 public:
  SharedLibraryBackend(std::shared_ptr<LibraryHandle> library, const vo_bench_plugin* plugin, vo_bench_handle* handle,
                       std::string path)
      : library_(std::move(library)), plugin_(plugin), handle_(handle), path_(std::move(path)) {}
  ~SharedLibraryBackend() override { plugin_->destroy(handle_); }
  SharedLibraryBackend(const SharedLibraryBackend&) = delete;
  SharedLibraryBackend& operator=(const SharedLibraryBackend&) = delete;

  std::string name() const override { return plugin_->name != nullptr ? plugin_->name : path_; }
  TranslationScale scale() const override {
    return plugin_->translation_scale == VO_BENCH_METRIC ? TranslationScale::kMetric : TranslationScale::kUpToScale;
  }

  void BeginSequence(const SequenceBegin& begin) override {
    vo_bench_sequence_info info{};
    info.sequence_id = begin.sequence_id.c_str();
    info.width = begin.width;
    info.height = begin.height;
    info.rate_hz = begin.rate_hz;
    if (begin.camera && begin.camera->has_intrinsics()) {
      info.has_camera = 1;
      info.fx = begin.camera->fx;
      info.fy = begin.camera->fy;
      info.cx = begin.camera->cx;
      info.cy = begin.camera->cy;
    }
    if (plugin_->begin_sequence(handle_, &info) == VO_BENCH_ERROR) Fail("begin_sequence");
    first_ = true;
  }

  std::optional<Rigid3d> ProcessFrame(const FrameInput& frame) override {
    vo_bench_frame input{};
    input.index = frame.index;
    input.t_ns = frame.t_ns;
    input.image_path = frame.image_path.c_str();
    if (!frame.image.empty()) {
      if (frame.image.depth() != CV_8U || (frame.image.channels() != 1 && frame.image.channels() != 3)) {
        throw BackendError(BackendFailure::kError, "image of frame " + std::to_string(frame.index) +
                                                       " is not 8-bit gray or BGR; the plugin ABI carries only those");
      }
      input.width = frame.image.cols;
      input.height = frame.image.rows;
      input.channels = frame.image.channels();
      input.stride = static_cast<std::int32_t>(frame.image.step[0]);
      input.data = frame.image.ptr<std::uint8_t>();
    }
    double pose[12];
    for (double& value : pose) value = std::nan("");
    const std::int32_t status = plugin_->process_frame(handle_, &input, pose);
    const bool first = first_;
    first_ = false;
    if (status == VO_BENCH_ERROR) Fail("process_frame (frame " + std::to_string(frame.index) + ")");
    if (status == VO_BENCH_FIRST_FRAME) {
      if (!first) {
        throw BackendError(BackendFailure::kProtocol, name() + ": answered 'first frame' for frame " +
                                                          std::to_string(frame.index) + ", which is not the first");
      }
      return std::nullopt;
    }
    if (status != VO_BENCH_OK) {
      throw BackendError(BackendFailure::kProtocol,
                         name() + ": process_frame returned unknown status " + std::to_string(status));
    }
    if (first) {
      throw BackendError(BackendFailure::kProtocol,
                         name() + ": returned a pose for the first frame of the sequence; expected VO_BENCH_FIRST_FRAME");
    }
    Eigen::Matrix<double, 3, 4> m;
    for (int r = 0; r < 3; ++r) {
      for (int c = 0; c < 4; ++c) {
        const double value = pose[4 * r + c];
        if (!std::isfinite(value)) {
          throw BackendError(BackendFailure::kInvalidPose, name() + ": frame " + std::to_string(frame.index) +
                                                               ": pose entry " + std::to_string(4 * r + c) +
                                                               " is not a finite number");
        }
        m(r, c) = value;
      }
    }
    Rigid3d result(m.leftCols<3>(), m.col(3));
    if (!IsRotation(result.rotation, 1e-3)) {
      throw BackendError(BackendFailure::kInvalidPose, name() + ": frame " + std::to_string(frame.index) +
                                                           ": the 3x3 block is not a rotation (orthonormality error " +
                                                           std::to_string(OrthonormalityError(result.rotation)) + ")");
    }
    return result;
  }

  void EndSequence() override {
    if (plugin_->end_sequence(handle_) == VO_BENCH_ERROR) Fail("end_sequence");
  }

 private:
  [[noreturn]] void Fail(const std::string& call) {
    const char* message = plugin_->last_error(handle_);
    throw BackendError(BackendFailure::kError,
                       name() + ": " + call + " failed: " + (message != nullptr && *message ? message : "(no message)"));
  }

  std::shared_ptr<LibraryHandle> library_;
  const vo_bench_plugin* plugin_;
  vo_bench_handle* handle_;
  std::string path_;
  bool first_ = true;
};

}  // namespace

std::unique_ptr<Backend> LoadSharedLibraryBackend(const std::filesystem::path& library,
                                                  const std::string& config_json) {
  const std::string path = library.string();
  std::error_code ec;
  if (!std::filesystem::is_regular_file(library, ec)) {
    throw InputError(path, 0, "plugin library not found; expected a shared library file (.so)");
  }
  auto owner = std::make_shared<LibraryHandle>();
  // A path with a '/' makes dlopen load exactly this file, never a search-path match.
  const std::string load_path = library.has_parent_path() ? path : "./" + path;
  owner->handle = dlopen(load_path.c_str(), RTLD_NOW | RTLD_LOCAL);
  if (owner->handle == nullptr) throw InputError(path, 0, "dlopen failed: " + DlError());
  dlerror();
  void* symbol = dlsym(owner->handle, VO_BENCH_PLUGIN_ENTRY_V1);
  if (symbol == nullptr) {
    throw InputError(path, 0,
                     std::string("symbol ") + VO_BENCH_PLUGIN_ENTRY_V1 + " not found (" + DlError() +
                         "); expected a vo-bench plugin exporting it (benchmark/backends/plugin_abi.h)");
  }
  vo_bench_plugin_entry_v1 entry;
  static_assert(sizeof(entry) == sizeof(symbol));
  std::memcpy(&entry, &symbol, sizeof(entry));  // POSIX object-to-function pointer conversion
  const vo_bench_plugin* plugin = entry(VO_BENCH_PLUGIN_ABI_VERSION);
  if (plugin == nullptr) {
    throw InputError(path, 0,
                     "the plugin refused host ABI version " + std::to_string(VO_BENCH_PLUGIN_ABI_VERSION));
  }
  if (plugin->abi_version != VO_BENCH_PLUGIN_ABI_VERSION) {
    throw InputError(path, 0,
                     "plugin ABI version " + std::to_string(plugin->abi_version) + "; expected " +
                         std::to_string(VO_BENCH_PLUGIN_ABI_VERSION) + " (rebuild it against this plugin_abi.h)");
  }
  if (plugin->struct_size < sizeof(vo_bench_plugin)) {
    throw InputError(path, 0,
                     "plugin function table of " + std::to_string(plugin->struct_size) + " bytes; expected " +
                         std::to_string(sizeof(vo_bench_plugin)));
  }
  if (plugin->create == nullptr || plugin->destroy == nullptr || plugin->begin_sequence == nullptr ||
      plugin->process_frame == nullptr || plugin->end_sequence == nullptr || plugin->last_error == nullptr) {
    throw InputError(path, 0, "plugin function table has a NULL function; expected every function set");
  }
  if (plugin->translation_scale != VO_BENCH_METRIC && plugin->translation_scale != VO_BENCH_UP_TO_SCALE) {
    throw InputError(path, 0,
                     "plugin translation_scale " + std::to_string(plugin->translation_scale) +
                         "; expected VO_BENCH_METRIC (0) or VO_BENCH_UP_TO_SCALE (1)");
  }
  char error[1024] = {0};
  vo_bench_handle* handle = plugin->create(config_json.c_str(), error, sizeof(error));
  if (handle == nullptr) {
    error[sizeof(error) - 1] = '\0';
    throw BackendError(BackendFailure::kError,
                       path + ": plugin create() failed: " + (error[0] != '\0' ? error : "(no message)"));
  }
  return std::make_unique<SharedLibraryBackend>(std::move(owner), plugin, handle, path);
}

}  // namespace vo
