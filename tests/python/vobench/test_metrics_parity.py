"""vobench.evaluate against `vo-bench eval --format json --segments`, for every protocol and
alignment: on the KITTI 00 ORB-SLAM2 fixture and on generated trajectories (rows, timestamps,
frame ids, the directory form with its aggregate). Every number must agree to 1e-12 (relative
above 1); they come from the same C++ functions, so the largest difference is expected to be 0.
The arrays are checked against the document they come with."""

import math

import numpy as np
import pytest

import vobench
from conftest import cli_json, largest_difference, run_cli

TOLERANCE = 1e-12
PROTOCOLS = [p.name for p in vobench.protocols()]
ALIGNMENTS = [a.id for a in vobench.alignments()]


def cli_eval(paths, protocol, align, *extra):
    return cli_json("eval", *paths, "--protocol", protocol, "--align", align, "--format", "json", "--segments",
                    *extra)


def check_arrays(result):
    """The arrays of each sequence hold what the document summarises."""
    for document, arrays in zip(result["sequences"], result.arrays):
        assert arrays.name == document["sequence"]
        rows = document["segment_errors"]["rows"]
        assert list(arrays.segment_errors.dtype.names) == document["segment_errors"]["columns"]
        assert len(arrays.segment_errors) == len(rows) == document["segments"]
        if rows:
            assert np.array_equal(np.array([list(r) for r in arrays.segment_errors.tolist()], dtype=float),
                                  np.array(rows, dtype=float))
        for row, length in zip(arrays.per_length, document["per_length"]):
            assert row["length_m"] == length["length_m"] and row["segments"] == length["segments"]
            for key in ("t_err", "r_err"):
                if length[key] is None:
                    assert math.isnan(row[key])
                else:
                    assert row[key] == length[key]
        # ATE is the RMSE of the per-frame errors; the RPE statistics summarise the pairs.
        assert len(arrays.ape_m) == document["frames"] == len(arrays.gt) == len(arrays.estimate)
        assert abs(math.sqrt(np.mean(arrays.ape_m ** 2)) - document["ate"]) <= 1e-12 * max(1.0, document["ate"])
        for key in ("rpe_frames", "rpe_distance"):
            pairs = getattr(arrays, key)
            stats = document[key]["translation_m"]
            if stats is None:
                assert len(pairs) == 0
                continue
            assert len(pairs) == stats["count"]
            assert np.all(pairs["last"] > pairs["first"])
            assert pairs["translation_m"].max() == stats["max"] and pairs["translation_m"].min() == stats["min"]
            assert abs(np.median(pairs["rotation_deg"]) - document[key]["rotation_deg"]["median"]) <= 1e-12


def compare(expected, result):
    difference = largest_difference(expected, dict(result))
    assert difference <= TOLERANCE, difference
    return difference


@pytest.mark.parametrize("protocol", PROTOCOLS)
@pytest.mark.parametrize("align", ALIGNMENTS)
def test_kitti00_orbslam2_files_and_arrays(fixtures, protocol, align):
    gt = fixtures / "kitti/poses/00.txt"
    est = fixtures / "kitti/estimates/00_orbslam2.txt"
    expected = cli_eval([gt, est], protocol, align)
    from_files = vobench.evaluate(gt, est, protocol=protocol, align=align, segments=True)
    compare(expected, from_files)
    check_arrays(from_files)
    # The same poses as arrays (the zero-copy views of the read trajectories, and N x 4 x 4 copies).
    g, e = vobench.read_trajectory(gt), vobench.read_trajectory(est)
    for gt_poses, est_poses in ((g.poses, e.poses), (g.matrices(), e.matrices()),
                                (g.poses.reshape(-1, 12), e.poses.reshape(-1, 12))):
        from_arrays = vobench.evaluate(gt_poses, est_poses, vobench.protocol(protocol), vobench.alignment(align),
                                       name="00_orbslam2", gt_name=str(gt), est_name=str(est), segments=True)
        compare(expected, from_arrays)
    if protocol == "kitti" and align == "none":
        sequence = from_arrays["sequences"][0]
        assert sequence["segments"] == 3283
        assert round(sequence["t_err"], 4) == 0.6997 and round(sequence["r_err"], 4) == 0.2533


@pytest.fixture(scope="module")
def simulated(tmp_path_factory):
    out = tmp_path_factory.mktemp("simulated")
    run_cli("simulate-trajectories", "--out", out, "--sequences", 3, "--frames", 1500, "--seed", 5)
    return out


@pytest.mark.parametrize("protocol", PROTOCOLS)
@pytest.mark.parametrize("align", ALIGNMENTS)
def test_generated_directory_form_with_aggregate(simulated, protocol, align):
    expected = cli_eval([simulated / "gt", simulated / "est"], protocol, align)
    result = vobench.evaluate(simulated / "gt", simulated / "est", protocol=protocol, align=align, segments=True)
    compare(expected, result)
    assert result["aggregate"]["sequences"] == 3
    check_arrays(result)
    # Each sequence again from arrays: the same rows, without the aggregate.
    for row in expected["sequences"]:
        gt = vobench.read_trajectory(row["pairing"]["gt"])
        est = vobench.read_trajectory(row["pairing"]["estimate"])
        single = vobench.evaluate(gt, est, protocol, align, name=row["sequence"], gt_name=row["pairing"]["gt"],
                                  est_name=row["pairing"]["estimate"], segments=True)
        assert largest_difference(row, single["sequences"][0]) <= TOLERANCE


@pytest.fixture(scope="module")
def stamped(tmp_path_factory):
    """A generated drive at 10 Hz as TUM files: the estimate 3 ms late, every 7th pose missing."""
    out = tmp_path_factory.mktemp("stamped")
    truth = vobench.synthetic.random_drive(1300, 11)
    estimate = vobench.synthetic.noisy_estimate(truth, 12, scale=0.97, yaw_drift_rad=1e-4)
    stamps_ns = 1_400_000_000_000_000_000 + np.arange(len(truth), dtype=np.int64) * 100_000_000
    keep = np.arange(len(truth)) % 7 != 3
    vobench.write_trajectory(out / "gt.tum", truth, "tum", stamps_ns=stamps_ns)
    vobench.write_trajectory(out / "est.tum", estimate.poses[keep], "tum", stamps_ns=stamps_ns[keep] + 3_000_000)
    return out


@pytest.mark.parametrize("protocol", PROTOCOLS)
@pytest.mark.parametrize("align", ALIGNMENTS)
def test_generated_timestamps(stamped, protocol, align):
    gt_file, est_file = stamped / "gt.tum", stamped / "est.tum"
    expected = cli_eval([gt_file, est_file], protocol, align)
    assert expected["sequences"][0]["pairing"]["method"] == "timestamps"
    compare(expected, vobench.evaluate(gt_file, est_file, protocol=protocol, align=align, segments=True))
    # What the files hold, passed as poses and int64 stamps.
    gt, est = vobench.read_trajectory(gt_file), vobench.read_trajectory(est_file)
    result = vobench.evaluate(gt.poses, est.poses, protocol, align, name="est", gt_name=str(gt_file),
                              est_name=str(est_file), gt_stamps_ns=gt.stamps_ns, est_stamps_ns=est.stamps_ns,
                              segments=True)
    compare(expected, result)
    check_arrays(result)


@pytest.mark.parametrize("protocol", PROTOCOLS)
@pytest.mark.parametrize("align", ALIGNMENTS)
def test_generated_frame_ids(tmp_path, protocol, align):
    """An estimate in the 13-column form starting at frame 4 (as kitti-odom-eval's example)."""
    truth = vobench.synthetic.random_drive(1200, 21)
    estimate = vobench.synthetic.noisy_estimate(truth, 22, translation_sigma_m=0.05)
    vobench.write_trajectory(tmp_path / "gt.txt", truth, "kitti")
    ids = np.arange(4, len(truth), dtype=np.int64)
    vobench.write_trajectory(tmp_path / "est.txt", estimate.poses[4:], "kitti", frame_ids=ids)
    expected = cli_eval([tmp_path / "gt.txt", tmp_path / "est.txt"], protocol, align)
    assert expected["sequences"][0]["pairing"]["method"] == "frame_ids"
    gt, est = vobench.read_trajectory(tmp_path / "gt.txt"), vobench.read_trajectory(tmp_path / "est.txt")
    result = vobench.evaluate(gt, est.poses, protocol, align, name="est", gt_name=str(tmp_path / "gt.txt"),
                              est_name=str(tmp_path / "est.txt"), est_frame_ids=est.frame_ids, segments=True)
    compare(expected, result)


def test_protocols_and_alignments_as_objects():
    listed = cli_json("protocols", "--format", "json")
    assert [p.to_dict() for p in vobench.protocols()] == listed
    zerovo = vobench.protocol("zerovo")
    assert zerovo == vobench.protocol("zerovo/v1") and zerovo.id == "zerovo/v1"
    assert zerovo.segment_lengths_m == [100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0]
    assert [a.id for a in vobench.alignments()] == ["none", "scale", "per-frame-scale", "se3", "sim3"]
    assert not vobench.Alignment.NONE.privileged and vobench.Alignment.SIM3.privileged
    assert vobench.alignment("per-frame-scale") == vobench.Alignment.PER_FRAME_SCALE


def test_align_gives_the_transform_evaluate_reports(fixtures):
    gt = vobench.read_trajectory(fixtures / "kitti/poses/00.txt")
    est = vobench.read_trajectory(fixtures / "kitti/estimates/00_orbslam2.txt")
    aligned = vobench.align(gt, est, "sim3")
    document = vobench.evaluate(gt, est, align="sim3")["sequences"][0]
    transform = document["alignment_transform"]
    assert aligned["transform"]["scale"] == transform["scale"]
    assert aligned["transform"]["rotation"].ravel().tolist() == transform["rotation"]
    assert aligned["privileged"] and round(transform["scale"], 4) == 1.0047
    error = np.linalg.norm(aligned["gt"].positions - aligned["estimate"].positions, axis=1)
    assert abs(math.sqrt(np.mean(error ** 2)) - document["ate"]) <= 1e-12


def test_trajectory_round_trip_and_views(tmp_path, fixtures):
    gt = vobench.read_trajectory(fixtures / "kitti/poses/00.txt")
    poses = gt.poses
    assert poses.shape == (4541, 3, 4) and not poses.flags.writeable
    assert poses.base is not None  # a view of the C++ poses, not a copy
    assert np.array_equal(gt.matrices()[:, :3, :], poses)
    assert np.array_equal(gt.positions, poses[:, :, 3])
    times = vobench.read_kitti_times(fixtures / "kitti/times/00.txt")
    path = tmp_path / "traj.txt"
    vobench.write_trajectory(path, vobench.Trajectory(poses, frame_ids=np.arange(len(gt)) + 2), "kitti")
    back, info = vobench.read_trajectory(path, with_info=True)
    assert (info["format"], info["columns"]) == ("kitti", 13)
    assert np.array_equal(back.poses, poses) and back.frame_ids[0] == 2  # 17 significant digits: bit-exact
    # TUM and EuRoC store quaternions: exact rotations (KITTI's are orthonormal to ~1e-7 only)
    # come back within a few ulp.
    drive = vobench.synthetic.random_drive(len(times), 5)
    stamped = vobench.Trajectory(drive.poses, stamps_ns=times)
    for fmt, name in (("tum", "traj.tum"), ("euroc", "traj.csv")):
        vobench.write_trajectory(tmp_path / name, stamped, fmt)
        back, info = vobench.read_trajectory(tmp_path / name, with_info=True)
        assert info["format"] == fmt and np.array_equal(back.stamps_ns, times)
        assert np.abs(back.poses - drive.poses).max() < 1e-12 * max(1.0, np.abs(drive.poses).max())
    # Chaining the relative poses gives the re-based drive back (exact rotations; KITTI's would
    # compound their 1e-7 non-orthonormality over 4541 steps).
    chained = vobench.Trajectory.from_relative_poses(drive.relative_poses())
    assert np.abs(chained.poses - drive.rebased().poses).max() < 1e-7  # rounding over 4541 products
