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
        # ATE is the RMSE of the per-frame errors; the APE and RPE statistics summarise the arrays.
        ape = arrays.ape
        assert len(ape) == document["frames"] == len(arrays.gt) == len(arrays.estimate)
        assert abs(math.sqrt(np.mean(ape["translation_m"] ** 2)) - document["ate"]) <= 1e-12 * max(1.0, document["ate"])
        check_statistics(ape["translation_m"], document["ape"]["trans"])
        check_statistics(ape["rotation_deg"], document["ape"]["rot"])
        pairs = arrays.rpe
        assert len(pairs) == document["rpe"]["trans"]["count"]
        assert np.all(pairs["last"] > pairs["first"])
        check_statistics(pairs["translation_m"], document["rpe"]["trans"])
        check_statistics(pairs["rotation_deg"], document["rpe"]["rot"])


def check_statistics(values, stats):
    """evo's statistics (metrics/statistics.h) of a series, recomputed with NumPy."""
    assert len(values) == stats["count"]
    if len(values) == 0:
        assert stats["rmse"] is None and stats["mean"] is None
        return
    assert values.max() == stats["max"] and values.min() == stats["min"]
    expected = {"rmse": math.sqrt(np.mean(values ** 2)), "mean": np.mean(values), "median": np.median(values),
                "std": np.std(values), "sse": np.sum(values ** 2)}
    for key, value in expected.items():
        assert abs(value - stats[key]) <= 1e-9 * max(1.0, abs(value)), key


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


# `vo-bench eval` options and the same as vobench.evaluate keywords (names, enums and numbers).
KITTI_OPTIONS = [
    (["--rpe-delta", "100", "--rpe-unit", "m", "--rpe-pairs", "all"],
     dict(rpe_delta=100, rpe_unit=vobench.RpeUnit.METERS, rpe_pairs="all")),
    (["--rpe-delta", "10", "--rpe-unit", "deg", "--rpe-pairs-from", "est"],
     dict(rpe_delta=10.0, rpe_unit="deg", rpe_pairs_from=vobench.RpePairsFrom.ESTIMATE)),
    (["--protocol", "evo", "--rpe-delta", "50", "--rpe-unit", "m", "--rpe-pairs", "all", "--rpe-delta-tol", "0.2"],
     dict(protocol=vobench.protocol("evo"), rpe_delta=50, rpe_unit="m", rpe_pairs=vobench.RpePairs.ALL,
          rpe_delta_tol=0.2)),
    (["--rpe-delta", "5", "--rpe-unit", "frames"], dict(rpe_delta=5, rpe_unit="frames")),
    (["--align", "se3", "--align-frames", "50"], dict(align="se3", align_frames=50)),
    (["--align", "sim3", "--align-frames", "3"], dict(align=vobench.Alignment.SIM3, align_frames=3)),
    (["--align", "se3", "--align-frames", "1"], dict(align="se3", align_frames=1)),
    (["--align", "scale", "--align-origin"], dict(align="scale", align_origin=True)),
    (["--align", "posyaw", "--yaw-axis", "y"], dict(align="posyaw", yaw_axis="y")),
    (["--align", "7dof"], dict(align="7dof")),
    (["--est-axes", "ned"], dict(est_axes=vobench.Axes.NED)),
    (["--gt-axes", "flu", "--est-axes", "flu", "--align", "sim3"], dict(gt_axes="flu", est_axes="FLU", align="sim3")),
]


@pytest.mark.parametrize("cli, keywords", KITTI_OPTIONS, ids=[" ".join(c) for c, _ in KITTI_OPTIONS])
def test_kitti00_eval_options(fixtures, cli, keywords):
    gt = fixtures / "kitti/poses/00.txt"
    est = fixtures / "kitti/estimates/00_orbslam2.txt"
    expected = cli_json("eval", gt, est, "--format", "json", "--segments", *cli)
    result = vobench.evaluate(gt, est, segments=True, **keywords)
    compare(expected, result)
    check_arrays(result)
    g, e = vobench.read_trajectory(gt), vobench.read_trajectory(est)
    from_arrays = vobench.evaluate(g, e, name="00_orbslam2", gt_name=str(gt), est_name=str(est), segments=True,
                                   **keywords)
    compare(expected, from_arrays)


STAMPED_OPTIONS = [
    (["--t-start", "1400000010", "--t-end", "1400000090.05"], dict(t_start=1400000010, t_end=1400000090.05)),
    (["--interpolate-gt"], dict(interpolate_gt=True)),
    (["--interpolate-gt", "--max-interpolation-gap", "0.25", "--align", "sim3"],
     dict(interpolate_gt=True, max_interpolation_gap=0.25, align="sim3")),
    (["--time-offset", "-0.003", "--max-time-diff", "0.001"], dict(time_offset=-0.003, max_time_diff=0.001)),
    (["--rpe-delta", "20", "--rpe-unit", "m", "--t-end", "1400000100"], dict(rpe_delta=20, rpe_unit="m", t_end=1400000100)),
]


@pytest.mark.parametrize("cli, keywords", STAMPED_OPTIONS, ids=[" ".join(c) for c, _ in STAMPED_OPTIONS])
def test_generated_timestamps_eval_options(stamped, cli, keywords):
    gt_file, est_file = stamped / "gt.tum", stamped / "est.tum"
    expected = cli_json("eval", gt_file, est_file, "--format", "json", "--segments", *cli)
    result = vobench.evaluate(gt_file, est_file, segments=True, **keywords)
    compare(expected, result)
    check_arrays(result)
    gt, est = vobench.read_trajectory(gt_file), vobench.read_trajectory(est_file)
    from_arrays = vobench.evaluate(gt, est, name="est", gt_name=str(gt_file), est_name=str(est_file),
                                   segments=True, **keywords)
    compare(expected, from_arrays)


def test_protocols_and_alignments_as_objects():
    listed = cli_json("protocols", "--format", "json")
    assert [p.to_dict() for p in vobench.protocols()] == listed
    zerovo = vobench.protocol("zerovo")
    assert zerovo == vobench.protocol("zerovo/v1") and zerovo.id == "zerovo/v1"
    assert zerovo.segment_lengths_m == [100.0, 200.0, 300.0, 400.0, 500.0, 600.0, 700.0, 800.0]
    assert [a.id for a in vobench.alignments()] == ["none", "scale", "scale-7dof", "per-frame-scale", "se3", "sim3",
                                                    "posyaw"]
    assert not vobench.Alignment.NONE.privileged and vobench.Alignment.SIM3.privileged
    assert vobench.alignment("per-frame-scale") == vobench.Alignment.PER_FRAME_SCALE
    # The command line's aliases and any case.
    assert vobench.alignment("7dof") == vobench.Alignment.SIM3 and vobench.alignment("SE3") == vobench.Alignment.SE3
    evo = vobench.protocol("evo")
    assert (evo.rebase, evo.pose_inverse, evo.rotation_angle) == ("none", "transpose", "quaternion")
    assert evo.rpe == listed[[p["name"] for p in listed].index("evo")]["rpe"]
    assert [str(u) for u in vobench.RpeUnit.__members__.values()] == ["frames", "m", "deg", "rad"]
    assert [str(p) for p in vobench.RpePairs.__members__.values()] == ["consecutive", "all"]
    assert str(vobench.RpePairsFrom.GROUND_TRUTH) == "gt" and vobench.Axes.NED.id == "ned"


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
