"""vo-bench from Python: metrics, datasets and results stores over the C++ core.

    import vobench
    result = vobench.evaluate(gt_poses, est_poses, protocol="zerovo", align="sim3")
    result["sequences"][0]["t_err"], result.arrays[0].ape["translation_m"]

    kitti = vobench.open("/data/kitti", camera="image_2")
    sequence = kitti.load("00")
    sequence.poses, sequence.stamps_ns, sequence.intrinsics, sequence.read_image(0)

    store = vobench.Store("vo-bench.db")
    store.leaderboard(protocol="zerovo", as_frame=True)

Every number comes from the same C++ functions as the `vo-bench` command line;
docs/python.md has the tour.
"""

import os as _os

try:
    from . import _core
except ImportError as _error:  # the source folder python/vobench has no _core
    raise ImportError(
        "vobench: the compiled module vobench._core is not next to %s; import vobench from the build tree "
        "(PYTHONPATH=build/python) or from an installed copy, with the Python it was built for "
        "(/usr/bin/python3 on Debian): %s" % (_os.path.dirname(__file__), _error)) from _error

from ._core import (  # noqa: F401 (the public API)
    Alignment,
    Axes,
    Dataset,
    InputError,
    OptionError,
    Protocol,
    RpePairs,
    RpePairsFrom,
    RpeUnit,
    Sequence,
    SequenceInfo,
    StoreError,
    Trajectory,
    __version__,
    alignment,
    alignments,
    dataset_loaders,
    keep_freed_memory_in_process,
    protocol,
    protocols,
    read_kitti_times,
    read_trajectory,
    synthetic,
    umeyama,
    write_trajectory,
)
from ._results import Evaluation, SequenceArrays, align, evaluate  # noqa: F401
from .frame_pairs import FramePairs  # noqa: F401
from .tables import Store, to_dataframe  # noqa: F401


def _option_text(value):
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, _os.PathLike):
        return _os.fspath(value)
    return str(value)


def open(path_or_name, kind="auto", **loader_options):  # noqa: A001 (vobench.open, like the issue asks)
    """Opens a dataset: a folder (its loader detected, or `kind`), or a loader name whose root is
    the environment variable VO_BENCH_<NAME>_ROOT, as `vo-bench run --dataset` does.

    loader_options are the loader's --loader-option keys (camera="CAM_FRONT", keyframes_only=True,
    cache_dir=...); each loader rejects keys it does not know. Raises vobench.InputError with the
    command line's message when the folder is not a dataset.
    """
    options = {str(key): _option_text(value) for key, value in loader_options.items()}
    return _core._open_dataset(_os.fspath(path_or_name), kind, options)
