"""vobench.evaluate: `vo-bench eval` on arrays or files.

The C++ side (vobench._core._evaluate_arrays / _evaluate_paths, over
metrics/evaluation_run.h) computes everything and builds the document with the
command line's own JSON function; this module only picks the form and wraps
the result.
"""

import difflib
import functools
import inspect
import os

from . import _core


def _suggest_keywords(function):
    """A mistyped keyword raises TypeError naming the closest keywords (Python only says
    "unexpected keyword argument")."""
    parameters = inspect.signature(function).parameters

    @functools.wraps(function)
    def checked(*args, **kwargs):
        for key in kwargs:
            if key not in parameters:
                close = difflib.get_close_matches(key, list(parameters), n=3, cutoff=0.6)
                hint = "; did you mean %s?" % " or ".join(repr(c) for c in close) if close else ""
                raise TypeError("%s() got an unexpected keyword argument %r%s" % (function.__name__, key, hint))
        return function(*args, **kwargs)

    return checked


class SequenceArrays:
    """The arrays behind one sequence's numbers.

    name            the sequence name (as in the document's "sequence")
    segment_errors  structured array: first, last, length_m, t_err_m_per_m, r_err_rad_per_m,
                    speed_mps (the devkit's raw units), one row per segment
    per_length      structured array: length_m, segments, t_err (%), r_err (deg/100 m); NaN where a
                    length has no segment (null in the document)
    With series=True (the default):
    ape             structured array: translation_m, rotation_deg, one row per frame after the
                    alignment; ATE is the RMSE of ape["translation_m"], the document's "ape" its
                    statistics
    rpe             structured array: first, last, translation_m, rotation_deg, one row per pair of
                    the document's "rpe" (its delta, unit and pairs)
    gt, estimate    the Trajectory objects they were measured on: GT re-based as the protocol says,
                    the estimate re-based and aligned
    """

    __slots__ = ("name", "segment_errors", "per_length", "ape", "rpe", "gt", "estimate")

    def __init__(self, arrays):
        for key in self.__slots__:
            setattr(self, key, arrays.get(key))

    def __repr__(self):
        return "<vobench.SequenceArrays %s: %d segments, %s>" % (
            self.name, len(self.segment_errors), "series" if self.ape is not None else "no series")


class Evaluation(dict):
    """The document `vo-bench eval --format json` prints (same keys, same numbers), as a dict,
    with `arrays`: one SequenceArrays per entry of ["sequences"], in the same order."""

    def __init__(self, document, arrays):
        super().__init__(document)
        self.arrays = [SequenceArrays(a) for a in arrays]

    def __repr__(self):
        names = ", ".join(s["sequence"] for s in self["sequences"])
        return "<vobench.Evaluation %s, align %s: %s>" % (self["protocol"]["id"], self["alignment"], names)


def _is_path(value):
    return isinstance(value, (str, os.PathLike))


# The keywords below that are `vo-bench eval` options (metrics/evaluation_run.h's EvalRequest).
_EVAL_OPTIONS = tuple(_core._eval_option_names())
_FILE_ONLY = ("gt_format", "est_format", "gt_times", "strict_stamps", "allow_missing")


@_suggest_keywords
def evaluate(gt, est, protocol="zerovo", align="none", *, name="est", gt_name="gt", est_name="est",
             gt_stamps=None, gt_stamps_ns=None, gt_frame_ids=None,
             est_stamps=None, est_stamps_ns=None, est_frame_ids=None,
             align_frames=None, align_origin=False, yaw_axis="z",
             rpe_delta=None, rpe_unit=None, rpe_pairs=None, rpe_pairs_from=None, rpe_delta_tol=None,
             t_start=None, t_end=None, interpolate_gt=False, max_interpolation_gap=None,
             max_time_diff=0.01, time_offset=0.0, gt_axes="rdf", est_axes="rdf",
             gt_format="auto", est_format="auto", gt_times=None, strict_stamps=False, allow_missing=False,
             segments=False, series=True):
    """Scores an estimate against GT as `vo-bench eval` does and returns an Evaluation.

    Arrays: gt and est are vobench.Trajectory objects or pose arrays (N x 3 x 4, N x 4 x 4 or
    N x 12, row-major [R | t], camera-to-world); optional stamps (seconds) or stamps_ns (int64) and
    frame ids pair them as the files would be paired (timestamps, frame ids, else rows). The
    sequence is called `name`; gt_name and est_name stand in for the file names.

    Files: gt a trajectory file and est a file or a list of files (one sequence per estimate,
    named by its file stem), or gt and est two directories (files matched by name, plus the
    dataset aggregate); gt_format, est_format, gt_times, strict_stamps and allow_missing apply to
    files only.

    Every other keyword is the `vo-bench eval` option of the same name ('-' written '_'), with
    its default; None leaves it to the protocol or the default:
      protocol        a vobench.Protocol or its name ("zerovo", "kitti", "evo")
      align           a vobench.Alignment or its name (none, scale, scale-7dof, per-frame-scale,
                      se3, sim3, posyaw; 6dof/7dof as aliases); align_frames (first N poses),
                      align_origin, yaw_axis ("x", "y" or "z", for posyaw)
      rpe_delta, rpe_unit (vobench.RpeUnit or frames/m/deg/rad), rpe_pairs (RpePairs or
                      consecutive/all), rpe_pairs_from (RpePairsFrom or est/gt), rpe_delta_tol
      t_start, t_end  keep pairs stamped in [t_start, t_end] (seconds, the files' clock)
      interpolate_gt, max_interpolation_gap (s); max_time_diff (s); time_offset (s)
      gt_axes, est_axes  vobench.Axes or rdf/ned/flu/enu, converted to camera axes
    segments=True adds "segment_errors" to each sequence of the document (`--segments`); the
    arrays always carry them. series=False leaves out the per-frame and per-pair arrays.

    Raises vobench.InputError (a ValueError) with the command line's message on bad input, and
    vobench.OptionError (an InputError; .option, .value, .keyword) for a value that cannot be
    used ("--rpe-unit km: unknown unit; ...").
    """
    given = locals()
    options = {key: given[key] for key in _EVAL_OPTIONS}
    if gt_times is not None:
        options["gt_times"] = os.fspath(gt_times)
    if _is_path(gt):
        estimates = [est] if _is_path(est) else list(est)
        if not estimates or not all(_is_path(e) for e in estimates):
            raise TypeError("est: expected a file or directory path, or a list of file paths, with a GT path")
        unused = [k for k, v in (("gt_stamps", gt_stamps), ("gt_stamps_ns", gt_stamps_ns),
                                 ("gt_frame_ids", gt_frame_ids), ("est_stamps", est_stamps),
                                 ("est_stamps_ns", est_stamps_ns), ("est_frame_ids", est_frame_ids)) if v is not None]
        if unused:
            raise TypeError("%s: only for arrays; files carry their own stamps and frame ids" % ", ".join(unused))
        document, arrays = _core._evaluate_paths(
            [os.fspath(gt)] + [os.fspath(e) for e in estimates], options, bool(segments), bool(series))
        return Evaluation(document, arrays)
    if _is_path(est):
        raise TypeError("gt and est: expected both paths or both arrays; read the file with vobench.read_trajectory")
    defaults = {"gt_format": "auto", "est_format": "auto", "gt_times": None, "strict_stamps": False,
                "allow_missing": False}
    file_only = [k for k in _FILE_ONLY if options[k] != defaults[k]]
    if file_only:
        raise TypeError("%s: only for files" % ", ".join(file_only))
    document, arrays = _core._evaluate_arrays(
        gt, est, options, name, gt_name, est_name, gt_stamps, gt_stamps_ns, gt_frame_ids,
        est_stamps, est_stamps_ns, est_frame_ids, bool(segments), bool(series))
    return Evaluation(document, arrays)


@_suggest_keywords
def align(gt, est, align="sim3", protocol="zerovo", *, align_frames=None, align_origin=False, yaw_axis="z"):
    """Both trajectories re-based as `protocol` says, then the estimate aligned as evaluate() aligns
    it (the same options): {gt, estimate, alignment, privileged, frames_used, origin,
    transform: {scale, rotation, translation}}."""
    options = {"protocol": protocol, "align": align, "align_frames": align_frames, "align_origin": align_origin,
               "yaw_axis": yaw_axis}
    return _core._align(gt, est, options)
