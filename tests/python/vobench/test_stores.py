"""vobench.Store against `vo-bench report --format json` on a store holding the published ZeroVO
and ZeroVO+ results (`vo-bench import zerovo`) and an oracle run over the first 1200 frames of
KITTI 00 (long enough for 100..800 m segments, so segment errors are stored)."""

import os

import numpy as np
import pytest

import vobench
from conftest import FIXTURES, cli_json, run_cli

FRAMES = 1200


@pytest.fixture(scope="module")
def store(tmp_path_factory):
    if not FIXTURES.is_dir():
        pytest.skip("%s is absent: skipping the real-data check" % FIXTURES)
    work = tmp_path_factory.mktemp("store")
    db = work / "results.db"
    for method in ("ZeroVO", "ZeroVO+"):
        run_cli("import", "zerovo", FIXTURES / "zerovo_results" / method, "--method", method, "--db", db)
    # KITTI 00 with one real image and links to it inside the root (the loader reads only the
    # first image's header; the oracle never opens images).
    root = work / "kitti"
    images = root / "sequences" / "00" / "image_0"
    images.mkdir(parents=True)
    first = images / "000000.png"
    first.write_bytes((FIXTURES / "kitti/seq06_first51/image_l/000000.png").read_bytes())
    for i in range(1, FRAMES):
        os.symlink(first, images / ("%06d.png" % i))
    (root / "sequences" / "00" / "times.txt").write_text("".join("%e\n" % (i / 10.0) for i in range(FRAMES)))
    (root / "sequences" / "00" / "calib.txt").write_text((FIXTURES / "kitti/calib/00-02_calib.txt").read_text())
    (root / "poses").mkdir()
    lines = (FIXTURES / "kitti/poses/00.txt").read_text().splitlines()[:FRAMES]
    (root / "poses" / "00.txt").write_text("\n".join(lines) + "\n")
    run_cli("run", "--dataset", root, "--method", "oracle", "--method-option", "translation_sigma=0.05",
            "--method-option", "rotation_sigma=0.001", "--db", db)
    return db


def without_time(document):
    """The report without the moment it was generated (a field and the end of a provenance line).
    Only the "generated <time>" words go: a run that started or finished in the second the report
    was generated keeps its time (replacing every occurrence made the two reports differ then)."""
    document = dict(document)
    generated = "generated " + document.pop("generated_at")
    assert sum(line.endswith(generated) for line in document["provenance"]) == 1, document["provenance"]
    document["provenance"] = [line.replace(generated, "generated GENERATED") for line in document["provenance"]]
    return document


@pytest.mark.parametrize("protocol", ["zerovo", "kitti"])
def test_report_and_leaderboard_equal_the_cli(store, protocol):
    expected = cli_json("report", "--db", store, "--format", "json", "--protocol", protocol, "--sequences",
                        "--by", "condition")
    s = vobench.Store(store)
    actual = s.report(protocol=protocol, by="condition", sequences=True)
    assert without_time(actual) == without_time(expected)
    assert s.leaderboard(protocol=protocol) == expected["leaderboard"]
    methods = {row["method"] for row in expected["leaderboard"]}
    assert methods == {"ZeroVO", "ZeroVO+", "oracle"}
    only = s.leaderboard(protocol=protocol, datasets="kitti", methods=["ZeroVO+"])
    assert [(r["method"], r["dataset"]) for r in only] == [("ZeroVO+", "kitti")]


def test_runs_sequences_segments(store):
    s = vobench.Store(store)
    runs = s.runs()
    report = cli_json("report", "--db", store, "--format", "json", "--sequences")
    assert sorted(r["id"] for r in runs) == sorted(r["id"] for r in report["runs"])
    oracle = next(r for r in runs if r["method"] == "oracle")
    assert oracle["status"] == "finished" and oracle["protocol"] == "zerovo/v1"
    assert oracle["options"]["method_options"]["translation_sigma"] == 0.05
    (sequence,) = s.sequences(oracle["id"])
    assert sequence["sequence"] == "00" and sequence["status"] == "ok" and sequence["frames"] == FRAMES
    stored = next(r for r in report["sequences"] if r["run"] == oracle["id"])
    for key in ("t_err", "r_err", "ate", "s_err", "segments", "privileged", "alignment", "tags"):
        assert sequence[key] == stored[key], key
    segments = s.segments(oracle["id"], "00")
    assert len(segments) == sequence["segments"] > 100
    assert segments == s.segments(oracle["id"])  # the run's only sequence
    assert set(segments[0]) == {"sequence", "first", "last", "length_m", "t_err_m_per_m", "r_err_rad_per_m",
                                "speed_mps"}
    # The stored t_err is the mean of the stored segment errors, in %.
    mean = sum(row["t_err_m_per_m"] for row in segments) / len(segments) * 100
    assert abs(mean - sequence["t_err"]) <= 1e-12 * sequence["t_err"]
    everything = s.sequences()
    assert len(everything) == sum(len(s.sequences(r["id"])) for r in runs)
    gt = s.trajectory(oracle["id"], "00", "gt")
    estimate = s.trajectory(oracle["id"], "00")
    assert len(gt) == len(estimate) == FRAMES
    assert np.abs(gt.positions - estimate.positions).max() > 0  # the noise model moved it


def test_dataframes(store):
    pandas = pytest.importorskip("pandas")
    s = vobench.Store(store)
    frame = s.leaderboard(as_frame=True)
    assert isinstance(frame, pandas.DataFrame)
    assert list(frame["method"]) == [row["method"] for row in s.leaderboard()]
    assert len(s.sequences(as_frame=True)) == len(s.sequences())
    oracle = next(r for r in s.runs() if r["method"] == "oracle")
    segments = s.segments(oracle["id"], as_frame=True)
    assert list(segments.columns) == ["sequence", "first", "last", "length_m", "t_err_m_per_m", "r_err_rad_per_m",
                                      "speed_mps"]
    assert len(segments) == len(s.segments(oracle["id"]))
    assert len(s.runs(as_frame=True)) == len(s.runs())


def test_missing_store_is_an_input_error(tmp_path):
    with pytest.raises(vobench.InputError, match="no such results store"):
        vobench.Store(tmp_path / "none.db")
    created = vobench.Store(tmp_path / "new.db", create=True)
    assert created.runs() == [] and created.leaderboard() == []
    (tmp_path / "garbage.db").write_text("not sqlite")
    with pytest.raises(vobench.StoreError) as error:
        vobench.Store(tmp_path / "garbage.db")
    assert isinstance(error.value, vobench.InputError) and isinstance(error.value, ValueError)
    assert "garbage.db" in str(error.value)


def test_postgres_store(tmp_path):
    """The same reading over a PostgreSQL store (`vo-bench import --db URL`); runs under
    tests/cluster/with_postgres.sh (CTest python_vobench_stores_postgres), which starts a
    throwaway server on 127.0.0.1 and sets VO_BENCH_TEST_POSTGRES_URL."""
    url = os.environ.get("VO_BENCH_TEST_POSTGRES_URL")
    if not url:
        pytest.skip("VO_BENCH_TEST_POSTGRES_URL is unset: run under tests/cluster/with_postgres.sh")
    if not FIXTURES.is_dir():
        pytest.skip("%s is absent: skipping the real-data check" % FIXTURES)
    run_cli("import", "zerovo", FIXTURES / "zerovo_results" / "ZeroVO", "--method", "ZeroVO", "--db", url)
    s = vobench.Store(url)
    assert s.location == url and "postgres" in repr(s)
    expected = cli_json("report", "--db", url, "--format", "json", "--sequences", "--by", "condition")
    assert without_time(s.report(by="condition", sequences=True)) == without_time(expected)
    assert {r["method"] for r in s.runs()} == {"ZeroVO"} and len(s.runs()) == len(expected["runs"])
    assert len(s.sequences()) == len(expected["sequences"])
    with pytest.raises(vobench.StoreError) as error:
        vobench.Store(url.rsplit("/", 1)[0] + "/no_such_database")
    assert "no_such_database" in str(error.value)
