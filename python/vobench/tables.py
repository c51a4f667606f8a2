"""Results stores from Python: runs, sequences, segments and leaderboards as lists of dicts, or
pandas DataFrames when pandas is installed (Debian: python3-pandas)."""

import os

from . import _core


def to_dataframe(rows):
    """A pandas DataFrame of a list of dicts (one row each); pandas is imported only here."""
    try:
        import pandas
    except ImportError as error:
        raise ImportError("vobench: as_frame=True needs pandas (Debian: python3-pandas); "
                          "the lists of dicts need nothing") from error
    return pandas.DataFrame.from_records(rows)


def _rows(rows, as_frame):
    return to_dataframe(rows) if as_frame else rows


class Store:
    """A vo-bench results store (`vo-bench run --db FILE|URL`), read through the C++ ResultsStore.

    Store(location) opens an existing store: a SQLite file (vobench.InputError when there is
    none) or a postgresql:// URL; create=True creates an empty store instead. Records carry the
    store's fields; metrics are t_err (%), r_err (deg/100 m), ate (m), s_err and s_err_printed,
    None when undefined.
    """

    def __init__(self, location, create=False):
        self._store = _core._Store(os.fspath(location), bool(create))

    @property
    def location(self):
        """The file's absolute path, or the URL with its password masked."""
        return self._store.location

    def runs(self, as_frame=False):
        """Every run (one `vo-bench run` or shard): id, method, dataset, protocol, alignment, ..."""
        return _rows(self._store.runs(), as_frame)

    def sequences(self, run=None, as_frame=False):
        """The stored sequences of one run (all runs when run is None), each with its run_id."""
        return _rows(self._store.sequences(run), as_frame)

    def segments(self, run, sequence=None, as_frame=False):
        """Per-segment errors of a run (or of one sequence): sequence, first, last, length_m,
        t_err_m_per_m, r_err_rad_per_m, speed_mps."""
        return _rows(self._store.segments(run, sequence), as_frame)

    def trajectory(self, run, sequence, kind="estimate"):
        """The stored trajectory ("gt" or "estimate") of a sequence as a vobench.Trajectory."""
        return self._store.trajectory(run, sequence, kind)

    def report(self, protocol="zerovo", datasets=None, methods=None, by=None, metric="ate", sequences=False):
        """The document `vo-bench report --format json` writes (leaderboard, conditions, runs,
        footnotes, provenance; per-sequence rows with sequences=True). by: a tag, a list of tags (one
        breakdown each) or a list of lists (tags combined)."""
        return self._store.report(protocol, datasets, methods, by, metric, bool(sequences))

    def leaderboard(self, protocol="zerovo", datasets=None, methods=None, as_frame=False):
        """The leaderboard rows of `vo-bench report --format json`: method, dataset, metrics,
        sequences, failed, privileged, alignment, runs, notes."""
        return _rows(self.report(protocol, datasets, methods)["leaderboard"], as_frame)

    def __repr__(self):
        return "<vobench.Store %s>" % self.location
