// vobench metrics: Trajectory, trajectory files, protocols, alignments, the
// generated drives, and evaluate() over the functions `vo-bench eval` uses
// (metrics/evaluation_run.h), so that the numbers and JSON keys are the
// command line's by construction.

#include <algorithm>
#include <cctype>
#include <cstddef>
#include <limits>
#include <string>
#include <vector>

#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "metrics/alignment.h"
#include "metrics/axes.h"
#include "metrics/evaluation_json.h"
#include "metrics/evaluation_run.h"
#include "metrics/protocol.h"
#include "metrics/synthetic_drive.h"
#include "metrics/trajectory_io.h"
#include "python/src/bindings.h"
#include "python/src/convert.h"
#include "util/did_you_mean.h"
#include "util/input_error.h"

namespace vo::python {
namespace {

py::array ReadOnlyIntegers(const std::vector<std::int64_t>& values, py::handle owner) {
  py::array view(py::dtype::of<std::int64_t>(), {static_cast<py::ssize_t>(values.size())},
                 {static_cast<py::ssize_t>(sizeof(std::int64_t))}, values.data(), owner);
  py::detail::array_proxy(view.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return view;
}

py::dict SimilarityDict(const Sim3d& s) {
  py::array_t<double> rotation({3, 3});
  for (int r = 0; r < 3; ++r) {
    for (int c = 0; c < 3; ++c) rotation.mutable_at(r, c) = s.rotation(r, c);
  }
  py::array_t<double> translation(3);
  for (int r = 0; r < 3; ++r) translation.mutable_at(r) = s.translation(r);
  py::dict d;
  d["scale"] = s.scale;
  d["rotation"] = rotation;
  d["translation"] = translation;
  return d;
}

Eigen::Matrix3Xd PointsArg(const py::handle& object, const std::string& name) {
  const auto a = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(object);
  if (!a || a.ndim() != 2 || a.shape(1) != 3) ThrowInputError(name + ": expected an N x 3 array of points");
  Eigen::Matrix3Xd points(3, a.shape(0));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    for (int r = 0; r < 3; ++r) points(r, i) = a.at(i, r);
  }
  return points;
}

// The record layouts of the arrays evaluate() returns.
struct LengthRow {
  double length_m;
  std::int64_t segments;
  double t_err;  // %, NaN without segments (null in JSON)
  double r_err;  // deg/100 m
};
struct RpeRow {
  std::int64_t first;
  std::int64_t last;
  double translation_m;
  double rotation_deg;
};
struct ApeRow {
  double translation_m;
  double rotation_deg;
};

// Made once and never freed: a static py::dtype would be released after the
// interpreter is gone.
const py::dtype& RecordDtype(const std::vector<std::string>& names, const std::vector<std::string>& formats,
                             const std::vector<py::ssize_t>& offsets, py::ssize_t itemsize) {
  py::list n, f, o;
  for (std::size_t i = 0; i < names.size(); ++i) {
    n.append(py::str(names[i]));
    f.append(py::dtype(formats[i]));
    o.append(py::int_(offsets[i]));
  }
  return *new py::dtype(n, f, o, itemsize);
}

py::array SegmentArray(std::vector<SegmentError>&& segments) {
  // Viewed in place: first/last are size_t indices (< 2^63), shown as int64.
  static_assert(sizeof(SegmentError) == 6 * 8 && offsetof(SegmentError, last) == 8 &&
                    offsetof(SegmentError, length_m) == 16 && offsetof(SegmentError, speed_mps) == 40,
                "SegmentError is six 8-byte fields in SegmentErrorColumns() order");
  static const py::dtype& dtype = RecordDtype(SegmentErrorColumns(), {"<i8", "<i8", "<f8", "<f8", "<f8", "<f8"},
                                             {0, 8, 16, 24, 32, 40}, sizeof(SegmentError));
  return TakeVector(std::move(segments), dtype);
}

py::array PerLengthArray(const std::vector<LengthErrors>& per_length) {
  static const py::dtype& dtype =
      RecordDtype({"length_m", "segments", "t_err", "r_err"}, {"<f8", "<i8", "<f8", "<f8"},
                  {offsetof(LengthRow, length_m), offsetof(LengthRow, segments), offsetof(LengthRow, t_err),
                   offsetof(LengthRow, r_err)},
                  sizeof(LengthRow));
  std::vector<LengthRow> rows;
  rows.reserve(per_length.size());
  const double nan = std::numeric_limits<double>::quiet_NaN();
  for (const LengthErrors& l : per_length) {
    rows.push_back({l.length_m, static_cast<std::int64_t>(l.segments), l.segments ? ToPercent(l.t_err) : nan,
                    l.segments ? ToDegPer100m(l.r_err) : nan});
  }
  return TakeVector(std::move(rows), dtype);
}

py::array RpeArray(const RpeSeries& series) {
  static const py::dtype& dtype =
      RecordDtype({"first", "last", "translation_m", "rotation_deg"}, {"<i8", "<i8", "<f8", "<f8"},
                  {offsetof(RpeRow, first), offsetof(RpeRow, last), offsetof(RpeRow, translation_m),
                   offsetof(RpeRow, rotation_deg)},
                  sizeof(RpeRow));
  std::vector<RpeRow> rows(series.pairs.size());
  for (std::size_t k = 0; k < rows.size(); ++k) {
    rows[k] = {static_cast<std::int64_t>(series.pairs[k].first), static_cast<std::int64_t>(series.pairs[k].second),
               series.translation_m[k], series.rotation_deg[k]};
  }
  return TakeVector(std::move(rows), dtype);
}

py::array ApeArray(const ApeSeries& series) {
  static const py::dtype& dtype = RecordDtype({"translation_m", "rotation_deg"}, {"<f8", "<f8"},
                                             {offsetof(ApeRow, translation_m), offsetof(ApeRow, rotation_deg)},
                                             sizeof(ApeRow));
  std::vector<ApeRow> rows(series.translation_m.size());
  for (std::size_t i = 0; i < rows.size(); ++i) rows[i] = {series.translation_m[i], series.rotation_deg[i]};
  return TakeVector(std::move(rows), dtype);
}

// The evaluate() result: the `vo-bench eval --format json` document and, per
// sequence, its arrays. Segment errors and series are moved out of `result`.
py::tuple ToPythonResult(EvaluationResult&& result, bool with_segments) {
  py::object document = ToPython(ToJson(result, with_segments));
  py::list arrays;
  for (ScoredTrajectory& s : result.sequences) {
    py::dict a;
    a["name"] = s.name;
    a["per_length"] = PerLengthArray(s.evaluation.per_length);
    a["segment_errors"] = SegmentArray(std::move(s.evaluation.segment_errors));
    if (s.series) {
      ErrorSeries& series = *s.series;
      a["ape"] = ApeArray(series.ape);
      a["rpe"] = RpeArray(series.rpe);
      a["gt"] = py::cast(std::move(series.gt));
      a["estimate"] = py::cast(std::move(series.estimate));
    }
    arrays.append(a);
  }
  return py::make_tuple(document, arrays);
}

// The keywords of vobench.evaluate that are `vo-bench eval` options, in
// EvalRequest's order; _results.py passes them as one dict.
const std::vector<std::string>& EvalOptionNames() {
  static const std::vector<std::string> names = {
      "protocol",      "align",          "align_frames",   "align_origin", "yaw_axis",   "rpe_delta",
      "rpe_unit",      "rpe_pairs",      "rpe_pairs_from", "rpe_delta_tol", "t_start",   "t_end",
      "interpolate_gt", "max_interpolation_gap", "max_time_diff", "time_offset", "gt_format", "est_format",
      "gt_axes",       "est_axes",       "gt_times",       "strict_stamps", "allow_missing"};
  return names;
}

double NumberArg(const py::handle& value, const char* keyword) {
  // bool is an int in Python; True is not a number of seconds.
  if (py::isinstance<py::bool_>(value) || !(py::isinstance<py::int_>(value) || py::isinstance<py::float_>(value) ||
                                            py::hasattr(value, "__float__"))) {
    throw py::type_error(std::string(keyword) + ": expected a number, found " +
                         py::str(py::type::of(value)).cast<std::string>());
  }
  return py::float_(py::reinterpret_borrow<py::object>(value)).cast<double>();
}

bool BoolArg(const py::handle& value, const char* keyword) {
  // True, False or a NumPy bool; not 1, "yes" or a list (a flag given a value by mistake).
  const bool numpy_bool = py::hasattr(py::module_::import("numpy"), "bool_") &&
                          py::isinstance(value, py::module_::import("numpy").attr("bool_"));
  if (!py::isinstance<py::bool_>(value) && !numpy_bool) {
    throw py::type_error(std::string(keyword) + ": expected True or False, found " +
                         py::str(py::type::of(value)).cast<std::string>());
  }
  const int truth = PyObject_IsTrue(value.ptr());
  if (truth < 0) throw py::error_already_set();
  return truth == 1;
}

// The dict of EvalOptionNames() to an EvalRequest; None leaves a field unset.
EvalRequest RequestArg(const py::dict& options) {
  for (const auto& [key, value] : options) {
    const std::string name = py::str(key).cast<std::string>();
    const std::vector<std::string>& known = EvalOptionNames();
    if (std::find(known.begin(), known.end(), name) == known.end()) {
      throw py::type_error("evaluate: unexpected option '" + name + "'; " + ExpectedNames(name, known));
    }
  }
  EvalRequest r;
  const auto given = [&](const char* key) -> py::object {
    if (!options.contains(key)) return py::none();
    return options[key];
  };
  const auto name = [&](const char* key, std::string& field) {
    if (py::object v = given(key); !v.is_none()) field = NameArg(v, key);
  };
  const auto optional_name = [&](const char* key, std::optional<std::string>& field) {
    if (py::object v = given(key); !v.is_none()) field = NameArg(v, key);
  };
  const auto number = [&](const char* key, double& field) {
    if (py::object v = given(key); !v.is_none()) field = NumberArg(v, key);
  };
  const auto optional_number = [&](const char* key, std::optional<double>& field) {
    if (py::object v = given(key); !v.is_none()) field = NumberArg(v, key);
  };
  const auto flag = [&](const char* key, bool& field) {
    if (py::object v = given(key); !v.is_none()) field = BoolArg(v, key);
  };
  name("protocol", r.protocol);
  name("align", r.align);
  if (py::object v = given("align_frames"); !v.is_none()) {
    if (py::isinstance<py::bool_>(v) || !py::hasattr(v, "__index__")) {
      throw py::type_error("align_frames: expected a number of poses (int), found " +
                           py::str(py::type::of(v)).cast<std::string>());
    }
    const long long frames = py::int_(v).cast<long long>();
    if (frames < 0) throw OptionError("--align-frames", std::to_string(frames), "expected at least 1 pose");
    r.align_frames = static_cast<std::size_t>(frames);
  }
  flag("align_origin", r.align_origin);
  name("yaw_axis", r.yaw_axis);
  optional_number("rpe_delta", r.rpe_delta);
  optional_name("rpe_unit", r.rpe_unit);
  optional_name("rpe_pairs", r.rpe_pairs);
  optional_name("rpe_pairs_from", r.rpe_pairs_from);
  optional_number("rpe_delta_tol", r.rpe_delta_tol);
  optional_number("t_start", r.t_start);
  optional_number("t_end", r.t_end);
  flag("interpolate_gt", r.interpolate_gt);
  optional_number("max_interpolation_gap", r.max_interpolation_gap);
  number("max_time_diff", r.max_time_diff);
  number("time_offset", r.time_offset);
  name("gt_format", r.gt_format);
  name("est_format", r.est_format);
  name("gt_axes", r.gt_axes);
  name("est_axes", r.est_axes);
  name("gt_times", r.gt_times);
  flag("strict_stamps", r.strict_stamps);
  flag("allow_missing", r.allow_missing);
  return r;
}

// The --align parse and message of `vo-bench eval`.
Alignment AlignmentArg(const py::handle& value) {
  EvalRequest request;
  request.align = NameArg(value, "align");
  return MakeEvalSettings(request).evaluation.alignment.mode;
}

// A vobench enum over `values`, each under its Python member name, with the
// command-line name as `id` and str().
template <typename Enum>
void NamedEnum(py::module_& m, const char* name, const char* doc,
               const std::vector<std::pair<const char*, Enum>>& values) {
  py::enum_<Enum> e(m, name, doc);
  for (const auto& [member, value] : values) e.value(member, value);
  e.def_property_readonly("id", [](Enum v) { return ToString(v); }, "the command-line name");
  // Replaced, not overloaded: py::enum_ defines its own __str__ ("RpeUnit.METERS").
  e.attr("__str__") = py::cpp_function([](Enum v) { return ToString(v); }, py::name("__str__"), py::is_method(e));
}

}  // namespace

void RegisterMetrics(py::module_& m) {
  py::class_<Trajectory>(m, "Trajectory",
                         "Camera-to-world poses T_world_cam with optional int64 ns stamps and frame ids.\n\n"
                         "Trajectory(poses, *, stamps=None, stamps_ns=None, frame_ids=None): poses N x 3 x 4, "
                         "N x 4 x 4 or N x 12 (row-major [R | t]), checked as a trajectory file's lines are.")
      .def(py::init([](py::handle poses, py::handle stamps, py::handle stamps_ns, py::handle frame_ids) {
             return ToTrajectory(poses, stamps, stamps_ns, frame_ids, "trajectory");
           }),
           py::arg("poses"), py::kw_only(), py::arg("stamps") = py::none(), py::arg("stamps_ns") = py::none(),
           py::arg("frame_ids") = py::none())
      .def("__len__", &Trajectory::size)
      .def_property_readonly(
          "poses", [](py::object self) { return PosesView(self.cast<const Trajectory&>(), self); },
          "N x 3 x 4 [R | t], a read-only view of the poses (no copy)")
      .def_property_readonly(
          "positions", [](py::object self) { return PositionsView(self.cast<const Trajectory&>(), self); },
          "N x 3 camera centres, a read-only view (no copy)")
      .def(
          "matrices", [](const Trajectory& t) { return PoseMatrices(t.poses); }, "N x 4 x 4 matrices (one copy)")
      .def_property_readonly(
          "stamps_ns",
          [](py::object self) -> py::object {
            const Trajectory& t = self.cast<const Trajectory&>();
            if (!t.has_stamps()) return py::none();
            return ReadOnlyIntegers(t.t_ns, self);
          },
          "int64 nanoseconds per pose (a read-only view), or None")
      .def_property_readonly(
          "stamps",
          [](const Trajectory& t) -> py::object {
            if (!t.has_stamps()) return py::none();
            std::vector<double> seconds(t.t_ns.size());
            for (std::size_t i = 0; i < seconds.size(); ++i) seconds[i] = static_cast<double>(t.t_ns[i]) * 1e-9;
            return TakeVector(std::move(seconds));
          },
          "seconds per pose (float64, a copy), or None")
      .def_property_readonly(
          "frame_ids",
          [](py::object self) -> py::object {
            const Trajectory& t = self.cast<const Trajectory&>();
            if (!t.has_frame_ids()) return py::none();
            return ReadOnlyIntegers(t.frame_ids, self);
          },
          "frame index per pose (13-column KITTI files), or None")
      .def(
          "rebased",
          [](const Trajectory& t, const std::string& inverse) {
            const std::optional<PoseInverse> parsed = ParsePoseInverse(inverse);
            if (!parsed) throw OptionError("inverse", inverse, ExpectedNames(inverse, {"matrix", "transpose"}));
            return RebasedOnFirstFrame(t, *parsed);
          },
          py::arg("inverse") = "matrix",
          "P_i := P_0^-1 P_i (what the zerovo and kitti protocols do first), P_0^-1 the matrix inverse or "
          "[R^T | -R^T t] (a protocol's pose_inverse)")
      .def(
          "relative_poses", [](const Trajectory& t) { return PoseMatrices(RelativePoses(t)); },
          "(N-1) x 4 x 4 T_(i-1,i) = P_(i-1)^-1 P_i")
      .def(
          "path_distances", [](const Trajectory& t) { return TakeVector(PathDistances(t)); },
          "cumulative path length from pose 0 in metres")
      .def_static(
          "from_relative_poses",
          [](py::handle relative) { return ChainRelativePoses(PosesFromArray(relative, "relative_poses")); },
          py::arg("relative_poses"), "P_0 = I, P_i = P_(i-1) T_i: the trajectory a backend's relative poses make")
      .def("__repr__", [](const Trajectory& t) {
        return "<vobench.Trajectory " + std::to_string(t.size()) + " poses" + (t.has_stamps() ? ", stamped" : "") +
               (t.has_frame_ids() ? ", frame ids" : "") + ">";
      });

  m.def(
      "read_trajectory",
      [](const std::filesystem::path& path, const std::string& format, bool keep_first_duplicate,
         bool with_info) -> py::object {
        TrajectoryReadOptions options;
        options.format = TrajectoryFormatOption(format, "format");
        options.duplicate_stamps = keep_first_duplicate ? DuplicateStamps::kKeepFirst : DuplicateStamps::kError;
        TrajectoryReadInfo info;
        Trajectory t;
        {
          py::gil_scoped_release release;
          t = ReadTrajectory(path, options, &info);
        }
        if (!with_info) return py::cast(std::move(t));
        py::dict d;
        d["format"] = ToString(info.format);
        d["columns"] = info.columns;
        d["lines"] = info.lines;
        d["dropped_duplicate_lines"] = info.dropped_duplicate_lines;
        return py::make_tuple(std::move(t), d);
      },
      py::arg("path"), py::arg("format") = "auto", py::kw_only(), py::arg("keep_first_duplicate") = false,
      py::arg("with_info") = false,
      "Reads a KITTI (12/13 columns), TUM (8/7 columns) or EuRoC file; format auto-detected per file. With "
      "with_info, returns (trajectory, {format, columns, lines, dropped_duplicate_lines}).");
  m.def(
      "write_trajectory",
      [](const std::filesystem::path& path, py::handle trajectory, const std::string& format, py::handle stamps,
         py::handle stamps_ns, py::handle frame_ids) {
        const Trajectory t = ToTrajectory(trajectory, stamps, stamps_ns, frame_ids, "trajectory");
        const TrajectoryFormat f = TrajectoryFormatOption(format, "format");
        py::gil_scoped_release release;
        WriteTrajectory(path, t, f);
      },
      py::arg("path"), py::arg("trajectory"), py::arg("format") = "auto", py::kw_only(), py::arg("stamps") = py::none(),
      py::arg("stamps_ns") = py::none(), py::arg("frame_ids") = py::none(),
      "Writes a Trajectory or pose array so that read_trajectory gives it back (17 significant digits).");
  m.def(
      "read_kitti_times", [](const std::filesystem::path& path) { return TakeVector(ReadKittiTimes(path)); },
      py::arg("path"),
      "KITTI times.txt as int64 nanoseconds (exact decimal rounding)");

  py::class_<Protocol>(m, "Protocol", "A named, versioned evaluation protocol (vobench.protocols()).")
      .def_property_readonly("id", &Protocol::Id)
      .def_readonly("name", &Protocol::name)
      .def_readonly("version", &Protocol::version)
      .def_readonly("description", &Protocol::description)
      .def_property_readonly("segment_lengths_m", [](const Protocol& p) { return p.segments.lengths_m; })
      .def_property_readonly("segment_step", [](const Protocol& p) { return p.segments.step; })
      // The rest as `vo-bench protocols --format json` names them (one definition: ToJson).
      .def_property_readonly("aggregation", [](const Protocol& p) { return ToPython(ToJson(p)["aggregation"]); })
      .def_property_readonly("rebase", [](const Protocol& p) { return ToString(p.rebase); },
                             "first-frame or none: what is done to both trajectories first")
      .def_property_readonly("pose_inverse", [](const Protocol& p) { return ToPython(ToJson(p)["pose_inverse"]); })
      .def_property_readonly("rotation_angle",
                             [](const Protocol& p) { return ToPython(ToJson(p)["rotation_angle"]); })
      .def_property_readonly("rpe", [](const Protocol& p) { return ToPython(ToJson(p)["rpe"]); },
                             "the RPE reported unless evaluate() asks for another: {delta, unit, pairs, pairs_from, "
                             "tolerance}")
      .def(
          "to_dict", [](const Protocol& p) { return ToPython(ToJson(p)); }, "as `vo-bench protocols --format json`")
      .def("__eq__", [](const Protocol& a, const Protocol& b) { return a.Id() == b.Id(); })
      .def("__hash__", [](const Protocol& p) { return py::hash(py::str(p.Id())); })
      .def("__str__", [](const Protocol& p) { return p.Id(); })
      .def("__repr__", [](const Protocol& p) { return "<vobench.Protocol " + p.Id() + ">"; });
  m.def(
      "protocols",
      [] {
        py::list list;
        for (const Protocol* p : Protocols()) list.append(py::cast(p, py::return_value_policy::reference));
        return list;
      },
      "Every protocol, as `vo-bench protocols` lists them.");
  m.def(
      "protocol", [](py::handle name) { return &ProtocolArg(name); }, py::arg("name"),
      py::return_value_policy::reference, "The protocol called name (\"zerovo\", \"kitti/v1\", \"evo\", ...).");

  py::enum_<Alignment> alignment_enum(m, "Alignment", "How the estimate is brought onto GT before scoring (--align).");
  for (Alignment a : AllAlignments()) {
    std::string upper = ToString(a);
    for (char& c : upper) c = c == '-' ? '_' : static_cast<char>(std::toupper(static_cast<unsigned char>(c)));
    alignment_enum.value(upper.c_str(), a);
  }
  alignment_enum.def_property_readonly("id", [](Alignment a) { return ToString(a); }, "the --align name")
      .def_property_readonly(
          "privileged", [](Alignment a) { return IsPrivileged(a); },
          "whether the mode uses GT (reports mark such results)");
  alignment_enum.attr("__str__") =
      py::cpp_function([](Alignment a) { return ToString(a); }, py::name("__str__"), py::is_method(alignment_enum));
  NamedEnum<RpeUnit>(m, "RpeUnit", "What the RPE delta counts (--rpe-unit).",
                     {{"FRAMES", RpeUnit::kFrames},
                      {"METERS", RpeUnit::kMeters},
                      {"DEGREES", RpeUnit::kDegrees},
                      {"RADIANS", RpeUnit::kRadians}});
  NamedEnum<RpePairs>(m, "RpePairs", "Which RPE pairs (--rpe-pairs): consecutive, or all (evo --all_pairs).",
                      {{"CONSECUTIVE", RpePairs::kConsecutive}, {"ALL", RpePairs::kAll}});
  NamedEnum<RpePairsFrom>(m, "RpePairsFrom", "Where RPE distances are measured (--rpe-pairs-from).",
                          {{"ESTIMATE", RpePairsFrom::kEstimate}, {"GROUND_TRUTH", RpePairsFrom::kGroundTruth}});
  NamedEnum<Axes>(m, "Axes", "The axis convention of a trajectory file (--gt-axes, --est-axes).",
                  {{"RDF", Axes::kRdf}, {"NED", Axes::kNed}, {"FLU", Axes::kFlu}, {"ENU", Axes::kEnu}});
  m.def(
      "alignments",
      [] {
        py::list list;
        for (Alignment a : AllAlignments()) list.append(py::cast(a));
        return list;
      },
      "Every alignment mode.");
  m.def(
      "alignment", [](py::handle name) { return AlignmentArg(name); }, py::arg("name"),
      "The alignment called name (\"none\", \"scale\", \"sim3\", \"7dof\", ...), in any case.");
  m.def(
      "_align",
      [](py::handle gt_poses, py::handle est_poses, const py::dict& options) {
        const EvalSettings settings = MakeEvalSettings(RequestArg(options));
        Trajectory gt = ToTrajectory(gt_poses, py::none(), py::none(), py::none(), "gt");
        Trajectory est = ToTrajectory(est_poses, py::none(), py::none(), py::none(), "est");
        if (gt.size() != est.size()) {
          ThrowInputError("est: " + std::to_string(est.size()) + " poses, gt has " + std::to_string(gt.size()) +
                          "; expected associated trajectories of equal length");
        }
        AlignmentResult result;
        {
          py::gil_scoped_release release;
          result = RebaseAndAlign(gt, est, *settings.protocol, settings.evaluation.alignment);
        }
        py::dict d;
        d["gt"] = py::cast(std::move(gt));
        d["estimate"] = py::cast(std::move(est));
        d["alignment"] = py::cast(result.mode);
        d["privileged"] = result.privileged;
        d["frames_used"] = result.frames_used;
        d["origin"] = result.origin;
        d["transform"] = SimilarityDict(result.transform);
        return d;
      },
      py::arg("gt"), py::arg("est"), py::arg("options"));
  m.def(
      "umeyama",
      [](py::handle src, py::handle dst, bool with_scale) {
        return SimilarityDict(UmeyamaAlignment(PointsArg(src, "src"), PointsArg(dst, "dst"), with_scale));
      },
      py::arg("src"), py::arg("dst"), py::arg("with_scale") = true,
      "Umeyama (1991): the similarity (rigid when not with_scale) minimising sum |dst_i - T src_i|^2; N x 3 points.");

  py::module_ synthetic = m.def_submodule("synthetic", "Generated drives (metrics/synthetic_drive.h).");
  synthetic.def("straight_drive", &StraightDrive, py::arg("frames"), py::arg("step_m") = 1.0,
                "The camera moving along its optical axis by step_m a frame.");
  synthetic.def("random_drive", &RandomDrive, py::arg("frames"), py::arg("seed") = 1,
                "Smooth turns, speed changes, stops and reversals at ~0.9 m/frame; deterministic for a seed.");
  synthetic.def(
      "noisy_estimate",
      [](py::handle truth, std::uint32_t seed, double translation_sigma_m, double rotation_sigma_rad, double scale,
         double yaw_drift_rad) {
        EstimateNoise noise;
        noise.translation_sigma_m = translation_sigma_m;
        noise.rotation_sigma_rad = rotation_sigma_rad;
        noise.scale = scale;
        noise.yaw_drift_rad = yaw_drift_rad;
        return NoisyEstimate(ToTrajectory(truth, py::none(), py::none(), py::none(), "truth"), seed, noise);
      },
      py::arg("truth"), py::arg("seed") = 1, py::kw_only(), py::arg("translation_sigma_m") = 0.02,
      py::arg("rotation_sigma_rad") = 0.002, py::arg("scale") = 1.0, py::arg("yaw_drift_rad") = 0.0,
      "truth with every relative pose perturbed, re-chained from its first pose.");

  m.def("_eval_option_names", &EvalOptionNames);
  m.def(
      "_evaluate_arrays",
      [](py::handle gt, py::handle est, const py::dict& options, const std::string& name, const std::string& gt_name,
         const std::string& est_name, py::handle gt_stamps, py::handle gt_stamps_ns, py::handle gt_frame_ids,
         py::handle est_stamps, py::handle est_stamps_ns, py::handle est_frame_ids, bool with_segments,
         bool with_series) {
        const EvalSettings settings = MakeEvalSettings(RequestArg(options));
        Trajectory g = ToTrajectory(gt, gt_stamps, gt_stamps_ns, gt_frame_ids, gt_name);
        Trajectory e = ToTrajectory(est, est_stamps, est_stamps_ns, est_frame_ids, est_name);
        ScoreOutputs outputs;
        outputs.series = with_series;
        EvaluationResult result;
        {
          py::gil_scoped_release release;
          result = EvaluateTrajectories(name, std::move(g), std::move(e), settings, gt_name, est_name, outputs);
        }
        return ToPythonResult(std::move(result), with_segments);
      });
  m.def("_evaluate_paths", [](const std::vector<std::string>& paths, const py::dict& options, bool with_segments,
                              bool with_series) {
    const EvalSettings settings = MakeEvalSettings(RequestArg(options));
    ScoreOutputs outputs;
    outputs.series = with_series;
    EvaluationResult result;
    {
      py::gil_scoped_release release;
      result = EvaluatePaths(paths, settings, outputs);
    }
    return ToPythonResult(std::move(result), with_segments);
  });
}

}  // namespace vo::python
