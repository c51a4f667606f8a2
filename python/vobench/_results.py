"""vobench.evaluate: `vo-bench eval` on arrays or files.

The C++ side (vobench._core._evaluate_arrays / _evaluate_paths, over
metrics/evaluation_run.h) computes everything and builds the document with the
command line's own JSON function; this module only picks the form and wraps
the result.
"""

import os

from . import _core


class SequenceArrays:
    """The arrays behind one sequence's numbers.

    name            the sequence name (as in the document's "sequence")
    segment_errors  structured array: first, last, length_m, t_err_m_per_m, r_err_rad_per_m,
                    speed_mps (the devkit's raw units), one row per segment
    per_length      structured array: length_m, segments, t_err (%), r_err (deg/100 m); NaN where a
                    length has no segment (null in the document)
    With series=True (the default):
    ape_m           per-frame position error after alignment (m); ATE is its RMSE
    rpe_frames      structured array: first, last, translation_m, rotation_deg, one row per pair
    rpe_distance    the same for the distance-based RPE
    gt, estimate    the Trajectory objects they were measured on: GT re-based on frame 0, the
                    estimate re-based and aligned
    """

    __slots__ = ("name", "segment_errors", "per_length", "ape_m", "rpe_frames", "rpe_distance", "gt", "estimate")

    def __init__(self, arrays):
        for key in self.__slots__:
            setattr(self, key, arrays.get(key))

    def __repr__(self):
        return "<vobench.SequenceArrays %s: %d segments, %s>" % (
            self.name, len(self.segment_errors), "series" if self.ape_m is not None else "no series")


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


def evaluate(gt, est, protocol="zerovo", align="none", *, name="est", gt_name="gt", est_name="est",
             gt_stamps=None, gt_stamps_ns=None, gt_frame_ids=None,
             est_stamps=None, est_stamps_ns=None, est_frame_ids=None,
             gt_format="auto", est_format="auto", gt_times=None, strict_stamps=False, allow_missing=False,
             max_time_diff=0.01, time_offset=0.0, segments=False, series=True):
    """Scores an estimate against GT as `vo-bench eval` does and returns an Evaluation.

    Arrays: gt and est are vobench.Trajectory objects or pose arrays (N x 3 x 4, N x 4 x 4 or
    N x 12, row-major [R | t], camera-to-world); optional stamps (seconds) or stamps_ns (int64) and
    frame ids pair them as the files would be paired (timestamps, frame ids, else rows). The
    sequence is called `name`; gt_name and est_name stand in for the file names.

    Files: gt a trajectory file and est a file or a list of files (one sequence per estimate,
    named by its file stem), or gt and est two directories (files matched by name, plus the
    dataset aggregate), with the options of `vo-bench eval` (gt_format, est_format, gt_times,
    strict_stamps, allow_missing).

    protocol: a vobench.Protocol or its name; align: a vobench.Alignment or its name.
    segments=True adds "segment_errors" to each sequence of the document (`--segments`); the
    arrays always carry them. series=False leaves out the per-frame and per-pair arrays.
    Raises vobench.InputError (a ValueError) with the command line's message on bad input.
    """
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
            [os.fspath(gt)] + [os.fspath(e) for e in estimates], protocol, align, gt_format, est_format,
            None if gt_times is None else os.fspath(gt_times), float(max_time_diff), float(time_offset),
            bool(strict_stamps), bool(allow_missing), bool(segments), bool(series))
        return Evaluation(document, arrays)
    if _is_path(est):
        raise TypeError("gt and est: expected both paths or both arrays; read the file with vobench.read_trajectory")
    file_only = [k for k, v in (("gt_format", gt_format != "auto"), ("est_format", est_format != "auto"),
                                ("gt_times", gt_times is not None), ("strict_stamps", strict_stamps),
                                ("allow_missing", allow_missing)) if v]
    if file_only:
        raise TypeError("%s: only for files" % ", ".join(file_only))
    document, arrays = _core._evaluate_arrays(
        gt, est, protocol, align, name, gt_name, est_name, gt_stamps, gt_stamps_ns, gt_frame_ids,
        est_stamps, est_stamps_ns, est_frame_ids, float(max_time_diff), float(time_offset),
        bool(segments), bool(series))
    return Evaluation(document, arrays)
