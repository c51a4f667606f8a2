// vobench datasets: any dataset a loader reads (loaders/loader.h), its
// sequences in the one sequence format (loaders/sequence.h) as arrays and
// dicts, and the pixels of a frame through the loaders' own image reader.

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>
#include <mutex>
#include <string>
#include <utility>
#include <vector>

#include <opencv2/imgproc.hpp>
#include <pybind11/stl.h>

#include "loaders/loader.h"
#include "loaders/sequence_json.h"
#include "loaders/youtube.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"
#include "util/input_error.h"

namespace vo::python {
namespace {

struct Dataset {
  std::unique_ptr<DatasetLoader> loader;
  std::vector<SequenceInfo> sequences;  // ListSequences() at open: cheap by the loader contract
  LoaderOptions options;
};

// A loaded sequence and the reader of its pixels. The reader keeps the last
// video open (sequential sampled frames decode forward), so it is used under
// a lock: several Python threads may read one sequence.
struct LoadedSequence {
  Sequence sequence;
  FrameImageReader reader;
  std::mutex reader_mutex;
};

std::vector<std::string> StringList(const py::handle& value, const char* what) {
  std::vector<std::string> out;
  if (value.is_none()) return out;
  if (py::isinstance<py::str>(value)) return {value.cast<std::string>()};
  for (const py::handle& item : value) {
    if (!py::isinstance<py::str>(item)) {
      throw py::type_error(std::string(what) + ": expected a string or a list of strings");
    }
    out.push_back(item.cast<std::string>());
  }
  return out;
}

std::pair<std::string, std::string> KeyValue(const std::string& text) {
  const std::size_t eq = text.find('=');
  if (eq == std::string::npos || eq == 0) ThrowInputError("tags: '" + text + "'; expected KEY=VALUE");
  return {text.substr(0, eq), text.substr(eq + 1)};
}

// {key: value}, "key=value", or a list of "key=value" / (key, value).
std::vector<std::pair<std::string, std::string>> TagList(const py::handle& value) {
  std::vector<std::pair<std::string, std::string>> out;
  if (value.is_none()) return out;
  if (py::isinstance<py::dict>(value)) {
    for (const auto& [k, v] : value.cast<py::dict>()) {
      out.emplace_back(py::str(k).cast<std::string>(), py::str(v).cast<std::string>());
    }
    return out;
  }
  if (py::isinstance<py::str>(value)) return {KeyValue(value.cast<std::string>())};
  for (const py::handle& item : value) {
    if (py::isinstance<py::str>(item)) {
      out.push_back(KeyValue(item.cast<std::string>()));
    } else {
      const auto pair = item.cast<std::pair<std::string, std::string>>();
      out.push_back(pair);
    }
  }
  return out;
}

std::size_t FrameIndex(const Sequence& s, py::ssize_t i) {
  const auto n = static_cast<py::ssize_t>(s.frames.size());
  if (i < 0) i += n;
  if (i < 0 || i >= n) {
    throw py::index_error("frame " + std::to_string(i) + " of a sequence of " + std::to_string(n) + " frames");
  }
  return static_cast<std::size_t>(i);
}

py::object Intrinsics(const Camera& c) {
  if (!c.has_intrinsics()) return py::none();
  py::array_t<double> k({3, 3});
  auto m = k.mutable_unchecked<2>();
  for (py::ssize_t r = 0; r < 3; ++r) {
    for (py::ssize_t col = 0; col < 3; ++col) m(r, col) = 0.0;
  }
  m(0, 0) = c.fx;
  m(1, 1) = c.fy;
  m(0, 2) = c.cx;
  m(1, 2) = c.cy;
  m(2, 2) = 1.0;
  return k;
}

const Camera& CameraOf(const Sequence& s, std::size_t i) {
  return s.frames[i].camera ? *s.frames[i].camera : s.camera;
}

// Per frame, NaN where a frame has no pose.
py::array FramePoses(const Sequence& s) {
  std::vector<Rigid3d> poses(s.frames.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  std::vector<bool> missing(s.frames.size(), false);
  for (std::size_t i = 0; i < s.frames.size(); ++i) {
    if (s.frames[i].T_world_cam) {
      poses[i] = *s.frames[i].T_world_cam;
    } else {
      missing[i] = true;
    }
  }
  py::array_t<double> out = PoseMatrices(poses);
  auto m = out.mutable_unchecked<3>();
  for (std::size_t i = 0; i < missing.size(); ++i) {
    if (!missing[i]) continue;
    for (py::ssize_t r = 0; r < 4; ++r) {
      for (py::ssize_t c = 0; c < 4; ++c) m(static_cast<py::ssize_t>(i), r, c) = nan;
    }
  }
  return out;
}

// T_(i, i+stride) = T_world_cam_i^-1 T_world_cam_(i+stride), NaN where either
// frame has no pose.
py::array FrameRelativePoses(const Sequence& s, std::size_t stride) {
  const std::size_t n = s.frames.size() > stride ? s.frames.size() - stride : 0;
  std::vector<Rigid3d> relative(n);
  std::vector<bool> missing(n, false);
  for (std::size_t i = 0; i < n; ++i) {
    const Frame& a = s.frames[i];
    const Frame& b = s.frames[i + stride];
    if (a.T_world_cam && b.T_world_cam) {
      relative[i] = RelativePose(*a.T_world_cam, *b.T_world_cam);
    } else {
      missing[i] = true;
    }
  }
  py::array_t<double> out = PoseMatrices(relative);
  auto m = out.mutable_unchecked<3>();
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (std::size_t i = 0; i < n; ++i) {
    if (!missing[i]) continue;
    for (py::ssize_t r = 0; r < 4; ++r) {
      for (py::ssize_t c = 0; c < 4; ++c) m(static_cast<py::ssize_t>(i), r, c) = nan;
    }
  }
  return out;
}

// The pixels, handed to NumPy without a copy (the array keeps the cv::Mat).
py::array ImageArray(cv::Mat image) {
  if (!image.isContinuous()) image = image.clone();
  auto owner = std::make_unique<cv::Mat>(std::move(image));
  const cv::Mat& m = *owner;
  std::vector<py::ssize_t> shape = {m.rows, m.cols};
  std::vector<py::ssize_t> strides = {static_cast<py::ssize_t>(m.step[0]), static_cast<py::ssize_t>(m.elemSize())};
  if (m.channels() > 1) {
    shape.push_back(m.channels());
    strides.push_back(static_cast<py::ssize_t>(m.elemSize1()));
  }
  py::capsule free_when_done(owner.get(), [](void* p) { delete static_cast<cv::Mat*>(p); });
  void* data = owner->data;
  owner.release();
  return py::array(py::dtype::of<std::uint8_t>(), shape, strides, data, free_when_done);
}

py::dict FrameDict(const Sequence& s, std::size_t i) {
  const Frame& f = s.frames[i];
  py::dict d;
  d["index"] = f.index;
  d["t_ns"] = f.t_ns;
  d["source_time"] = f.source_time;
  d["image_path"] = f.image_path;
  d["T_world_cam"] = f.T_world_cam ? py::object(PoseMatrices({*f.T_world_cam})[py::int_(0)]) : py::none();
  d["camera"] = f.camera ? ToPython(ToJson(*f.camera)) : py::none();
  d["pose_interpolated"] = f.pose_interpolated;
  return d;
}

}  // namespace

void RegisterDatasets(py::module_& m) {
  py::class_<SequenceInfo>(m, "SequenceInfo", "What listing a dataset gives without loading frames.")
      .def_readonly("id", &SequenceInfo::id)
      .def_readonly("split", &SequenceInfo::split)
      .def_readonly("frames", &SequenceInfo::frames, "0 when unknown without a full load")
      .def_readonly("has_gt", &SequenceInfo::has_gt)
      .def_property_readonly("tags", [](const SequenceInfo& s) { return ToPython(ToJson(s.tags)); })
      .def("__repr__", [](const SequenceInfo& s) {
        return "<vobench.SequenceInfo " + s.id + " split=" + s.split + " frames=" + std::to_string(s.frames) + ">";
      });

  py::class_<LoadedSequence>(m, "Sequence",
                             "One sequence in the one sequence format: frames (stamps, image paths, GT poses), "
                             "camera, condition tags with provenance, metadata.")
      .def_property_readonly("dataset", [](const LoadedSequence& s) { return s.sequence.dataset; })
      .def_property_readonly("id", [](const LoadedSequence& s) { return s.sequence.id; })
      .def_property_readonly("split", [](const LoadedSequence& s) { return s.sequence.split; })
      .def_property_readonly("has_gt", [](const LoadedSequence& s) { return s.sequence.has_gt; })
      .def("__len__", [](const LoadedSequence& s) { return s.sequence.frames.size(); })
      .def_property_readonly(
          "camera", [](const LoadedSequence& s) { return ToPython(ToJson(s.sequence.camera)); },
          "{width, height, fx, fy, cx, cy, provenance} as `vo-bench convert` writes it")
      .def_property_readonly(
          "camera_height", [](const LoadedSequence& s) { return ToPython(ToJson(s.sequence.camera_height)); },
          "{metres, source}: the camera's height above the road where the dataset gives it, else None")
      .def_property_readonly(
          "intrinsics", [](const LoadedSequence& s) { return Intrinsics(s.sequence.camera); },
          "3 x 3 K of the sequence camera, or None without intrinsics (a YouTube clip)")
      .def_property_readonly(
          "tags", [](const LoadedSequence& s) { return ToPython(ToJson(s.sequence.tags)); },
          "[{key, value, source, evidence}]: where each condition tag came from")
      .def(
          "tag",
          [](const LoadedSequence& s, const std::string& key) -> py::object {
            const std::optional<std::string> value = s.sequence.Tag(key);
            if (!value) return py::none();
            return py::str(*value);
          },
          py::arg("key"), "the first value of tag key, or None")
      .def_property_readonly("metadata", [](const LoadedSequence& s) { return ToPython(s.sequence.metadata); })
      .def_property_readonly(
          "frame_indices",
          [](const LoadedSequence& s) {
            std::vector<std::int64_t> v;
            v.reserve(s.sequence.frames.size());
            for (const Frame& f : s.sequence.frames) v.push_back(f.index);
            return TakeVector(std::move(v));
          },
          "the dataset's frame numbers (int64)")
      .def_property_readonly(
          "stamps_ns",
          [](const LoadedSequence& s) {
            std::vector<std::int64_t> v;
            v.reserve(s.sequence.frames.size());
            for (const Frame& f : s.sequence.frames) v.push_back(f.t_ns);
            return TakeVector(std::move(v));
          },
          "int64 nanoseconds per frame")
      .def_property_readonly(
          "source_times",
          [](const LoadedSequence& s) {
            std::vector<std::string> v;
            v.reserve(s.sequence.frames.size());
            for (const Frame& f : s.sequence.frames) v.push_back(f.source_time);
            return v;
          },
          "each frame's time as the source wrote it")
      .def_property_readonly(
          "image_paths",
          [](const LoadedSequence& s) {
            std::vector<std::string> v;
            v.reserve(s.sequence.frames.size());
            for (const Frame& f : s.sequence.frames) v.push_back(f.image_path);
            return v;
          },
          "absolute image paths (\"<video>#frame=<n>\" for a sampled video frame)")
      .def_property_readonly(
          "has_pose",
          [](const LoadedSequence& s) {
            py::array_t<bool> v(static_cast<py::ssize_t>(s.sequence.frames.size()));
            for (std::size_t i = 0; i < s.sequence.frames.size(); ++i) {
              v.mutable_at(static_cast<py::ssize_t>(i)) = s.sequence.frames[i].T_world_cam.has_value();
            }
            return v;
          },
          "whether each frame has a GT pose")
      .def_property_readonly(
          "pose_interpolated",
          [](const LoadedSequence& s) {
            py::array_t<bool> v(static_cast<py::ssize_t>(s.sequence.frames.size()));
            for (std::size_t i = 0; i < s.sequence.frames.size(); ++i) {
              v.mutable_at(static_cast<py::ssize_t>(i)) = s.sequence.frames[i].pose_interpolated;
            }
            return v;
          },
          "whether each frame's GT pose was interpolated between pose stamps")
      .def_property_readonly(
          "poses", [](const LoadedSequence& s) { return FramePoses(s.sequence); },
          "N x 4 x 4 T_world_cam per frame (OpenCV camera axes, one copy); NaN where a frame has no pose")
      .def(
          "ground_truth",
          [](const LoadedSequence& s, bool rebased) {
            Trajectory gt = s.sequence.GroundTruth();
            return rebased ? RebasedOnFirstFrame(gt) : gt;
          },
          py::arg("rebased") = false,
          "The GT poses as a Trajectory with stamps and frame ids (frames without a pose left out); rebased: "
          "P_0^-1 P_i as `vo-bench convert` writes poses/<name>.txt")
      .def(
          "relative_poses",
          [](const LoadedSequence& s, std::size_t stride) {
            if (stride == 0) ThrowInputError("stride: 0; expected a positive frame step");
            return FrameRelativePoses(s.sequence, stride);
          },
          py::arg("stride") = 1,
          "(N - stride) x 4 x 4 T_(i,i+stride) = T_world_cam_i^-1 T_world_cam_(i+stride); NaN without both poses")
      .def(
          "camera_of",
          [](const LoadedSequence& s, py::ssize_t i) { return ToPython(ToJson(CameraOf(s.sequence, FrameIndex(s.sequence, i)))); },
          py::arg("frame"), "the camera of a frame (its own when it differs from the sequence camera)")
      .def(
          "intrinsics_of",
          [](const LoadedSequence& s, py::ssize_t i) { return Intrinsics(CameraOf(s.sequence, FrameIndex(s.sequence, i))); },
          py::arg("frame"), "3 x 3 K of a frame's camera, or None")
      .def(
          "frame", [](const LoadedSequence& s, py::ssize_t i) { return FrameDict(s.sequence, FrameIndex(s.sequence, i)); },
          py::arg("index"),
          "{index, t_ns, source_time, image_path, T_world_cam (4 x 4 or None), camera (or None), pose_interpolated}")
      .def(
          "read_image",
          [](LoadedSequence& s, py::ssize_t i, const std::string& color) {
            const std::size_t k = FrameIndex(s.sequence, i);
            if (color != "rgb" && color != "bgr" && color != "gray") {
              ThrowInputError("color: '" + color + "'; expected rgb, bgr or gray");
            }
            cv::Mat image;
            {
              py::gil_scoped_release release;
              std::lock_guard<std::mutex> lock(s.reader_mutex);
              image = s.reader.Read(s.sequence.frames[k]);
              if (color == "rgb") cv::cvtColor(image, image, cv::COLOR_BGR2RGB);
              if (color == "gray") cv::cvtColor(image, image, cv::COLOR_BGR2GRAY);
            }
            return ImageArray(std::move(image));
          },
          py::arg("index"), py::arg("color") = "rgb",
          "The frame's pixels as H x W x 3 uint8 (rgb or bgr) or H x W (gray), decoded by the loaders' reader "
          "(image files and sampled video frames alike)")
      .def("__repr__", [](const LoadedSequence& s) {
        return "<vobench.Sequence " + s.sequence.dataset + "/" + s.sequence.id + " " +
               std::to_string(s.sequence.frames.size()) + " frames" + (s.sequence.has_gt ? ", GT" : "") + ">";
      });

  py::class_<Dataset>(m, "Dataset", "A dataset opened by its loader (vobench.open).")
      .def_property_readonly("name", [](const Dataset& d) { return d.loader->name(); }, "the loader's name")
      .def_property_readonly("root", [](const Dataset& d) { return d.loader->root().string(); })
      .def_property_readonly("options", [](const Dataset& d) { return d.options; })
      .def("__len__", [](const Dataset& d) { return d.sequences.size(); })
      .def_property_readonly("ids",
                             [](const Dataset& d) {
                               std::vector<std::string> ids;
                               for (const SequenceInfo& s : d.sequences) ids.push_back(s.id);
                               return ids;
                             })
      .def(
          "sequences",
          [](const Dataset& d, py::handle split, py::handle ids, py::handle tags) {
            SequenceSelection selection;
            selection.splits = StringList(split, "split");
            selection.ids = StringList(ids, "ids");
            selection.tags = TagList(tags);
            if (selection.splits.empty() && selection.ids.empty() && selection.tags.empty()) return d.sequences;
            // A selection that names what the dataset lacks, or selects nothing, fails as on the command line.
            return SelectRequiredSequences(d.sequences, selection,
                                           d.loader->root().string() + " (" + d.loader->name() + ")");
          },
          py::arg("split") = py::none(), py::arg("ids") = py::none(), py::arg("tags") = py::none(),
          "The listed sequences, selected as `--split`, `--sequence` and `--tag` select them: split and ids a "
          "string or a list, tags {key: value} or \"key=value\" strings (all must match).")
      .def(
          "load",
          [](const Dataset& d, const std::string& id) {
            auto loaded = std::make_unique<LoadedSequence>();
            py::gil_scoped_release release;
            loaded->sequence = d.loader->LoadSequence(id);
            return loaded;
          },
          py::arg("id"), "Loads one sequence (frames, camera, GT, tags, metadata).")
      .def("__repr__", [](const Dataset& d) {
        return "<vobench.Dataset " + d.loader->name() + " at " + d.loader->root().string() + ", " +
               std::to_string(d.sequences.size()) + " sequences>";
      });

  m.def(
      "_open_dataset",
      [](const std::string& path_or_name, const std::string& kind, const LoaderOptions& options) {
        const DatasetLocation location = LocateDataset(path_or_name, "path_or_name");
        if (location.root.empty()) {
          ThrowInputError(path_or_name + ": set " + location.variable +
                          " to the dataset's folder, or pass the folder itself");
        }
        auto dataset = std::make_unique<Dataset>();
        dataset->options = options;
        py::gil_scoped_release release;
        dataset->loader = OpenDataset(location.root, location.kind == "auto" ? kind : location.kind, options);
        dataset->sequences = dataset->loader->ListSequences();
        return dataset;
      },
      py::arg("path_or_name"), py::arg("kind"), py::arg("options"));
  m.def(
      "dataset_loaders",
      [] {
        py::list list;
        for (const LoaderRegistration& r : LoaderRegistry()) {
          py::dict d;
          d["name"] = r.name;
          d["description"] = r.description;
          list.append(d);
        }
        return list;
      },
      "The registered loaders, as `vo-bench datasets list --format json`.");
}

}  // namespace vo::python
