"""vobench.open views against `vo-bench convert` output for the fixtures: KITTI 06 (the 51 real
frames of kitti/seq06_first51 in a KITTI odometry layout), the real Argoverse 2 log (its Feather
tables, with camera frames at chosen stamps), the Lyft tables in nuScenes schema, and the rendered
sample of `vo-bench synth` with small options. Per sequence: ids, split, frames, stamps, image
paths, camera, tags with provenance, metadata and the GT poses (convert writes them re-based on
frame 0 with 17 significant digits, so they must agree bit for bit); and the selection by split,
id and tags against convert's --split, --sequence and --tag."""

import csv
import decimal
import json
import os
import shutil

import numpy as np
import pytest

import vobench
from conftest import cli_error, run_cli

AV2_LOG = "7fab2350-7eaf-3b7e-a39d-6937a4c1bede"


def convert(root, out, *options):
    run_cli("convert", root, "--out", out, *options)
    with open(out / "manifest.json", encoding="utf-8") as f:
        return json.load(f)


def check_against_manifest(dataset, manifest, out):
    assert manifest["dataset"] == dataset.name
    # convert records the root with symlinks and ".." resolved (the plain
    # loader's containment check compares against it); Dataset.root is the
    # path as given.
    assert manifest["source_root"] == os.path.realpath(dataset.root)
    for entry in manifest["sequences"]:
        sequence = dataset.load(entry["id"])
        assert (sequence.id, sequence.split, sequence.has_gt) == (entry["id"], entry["split"], entry["has_gt"])
        assert len(sequence) == entry["frames"]
        assert sequence.camera == entry["camera"]
        assert sequence.camera_height == entry["camera_height"]
        assert sequence.tags == entry["tags"]
        assert sequence.metadata == entry["metadata"]
        assert sequence.stamps_ns.tolist() == entry["t_ns"]
        assert sequence.image_paths == entry["image_sources"]
        # times/<name>.txt: seconds since the first frame, exact decimals of the ns stamps.
        with open(out / entry["files"]["times"], encoding="utf-8") as f:
            seconds = [decimal.Decimal(line) for line in f.read().split()]
        stamps = sequence.stamps_ns
        assert [int(s * 10 ** 9) for s in seconds] == (stamps - stamps[0]).tolist() if len(stamps) else seconds == []
        with open(out / entry["files"]["intrinsics"], encoding="utf-8") as f:
            fx, fy, cx, cy, width, height = f.read().split()
        camera = sequence.camera
        assert [float(fx), float(fy), float(cx), float(cy), int(width), int(height)] == \
            [camera["fx"], camera["fy"], camera["cx"], camera["cy"], camera["width"], camera["height"]]
        if camera["fx"] > 0:
            K = sequence.intrinsics
            assert K[0, 0] == camera["fx"] and K[1, 1] == camera["fy"] and K[0, 2] == camera["cx"]
        else:
            assert sequence.intrinsics is None
        if entry["files"]["poses"] is None:
            assert not np.any(sequence.has_pose) or not entry["has_gt"]
            continue
        written = vobench.read_trajectory(out / entry["files"]["poses"], "kitti")
        gt = sequence.ground_truth(rebased=True)
        assert np.array_equal(written.poses, gt.poses)
        if entry["poses_form"] == "kitti13":
            assert np.array_equal(written.frame_ids, gt.frame_ids)
        # The per-frame poses: the same GT, unrebased, NaN where a frame has none.
        has_pose = sequence.has_pose
        assert np.array_equal(sequence.poses[has_pose][:, :3, :], sequence.ground_truth().poses)
        assert np.all(np.isnan(sequence.poses[~has_pose]))
    return len(manifest["sequences"])


def kitti06_root(fixtures, root):
    seq = root / "sequences" / "06"
    (seq / "image_0").mkdir(parents=True)
    for i in range(51):
        shutil.copyfile(fixtures / "kitti/seq06_first51/image_l" / ("%06d.png" % i), seq / "image_0" / ("%06d.png" % i))
    (seq / "times.txt").write_text("".join("%e\n" % (i / 10.0) for i in range(51)))
    shutil.copyfile(fixtures / "kitti/seq06_first51/calib.txt", seq / "calib.txt")
    (root / "poses").mkdir()
    shutil.copyfile(fixtures / "kitti/seq06_first51/poses.txt", root / "poses" / "06.txt")
    return root


def test_kitti06_frames(fixtures, tmp_path):
    root = kitti06_root(fixtures, tmp_path / "kitti")
    manifest = convert(root, tmp_path / "plain")
    dataset = vobench.open(root)
    assert dataset.name == "kitti" and dataset.ids == ["06"]
    assert check_against_manifest(dataset, manifest, tmp_path / "plain") == 1
    sequence = dataset.load("06")
    assert len(sequence) == 51 and sequence.camera["width"] == 1226 and sequence.camera["provenance"] == "calibrated"
    assert [t["key"] for t in sequence.tags] == ["time_of_day", "weather", "location"]
    assert all(t["source"] == "dataset_field" for t in sequence.tags)
    # The image reader: the real PNG, gray (KITTI image_0) and as color.
    gray = sequence.read_image(0, "gray")
    assert gray.shape == (370, 1226) and gray.dtype == np.uint8
    rgb, bgr = sequence.read_image(50), sequence.read_image(-1, "bgr")
    assert rgb.shape == (370, 1226, 3) and np.array_equal(rgb, bgr[:, :, ::-1])
    with pytest.raises(IndexError):
        sequence.read_image(51)
    # Options reach the loader, which rejects what it does not know (the CLI's message).
    expected = cli_error("convert", root, "--out", tmp_path / "again", "--loader-option", "colour=1")
    with pytest.raises(vobench.InputError) as error:
        vobench.open(root, colour=1)
    assert str(error.value) == expected


def test_argoverse2_log(fixtures, tmp_path):
    with open(fixtures / "argoverse2/decoded_csv/sensor/val" / AV2_LOG / "city_SE3_egovehicle.csv") as f:
        pose_stamps = [int(row["timestamp_ns"]) for row in csv.DictReader(f)]
    assert len(pose_stamps) == 2706
    # Frames at exact pose stamps, between two (interpolated), and outside (dropped).
    images = [pose_stamps[0] - 1000, pose_stamps[5], pose_stamps[100] + (pose_stamps[101] - pose_stamps[100]) // 3,
              pose_stamps[2000], pose_stamps[-1] + 1]
    root = tmp_path / "av2"
    log = root / "val" / AV2_LOG
    (log / "calibration").mkdir(parents=True)
    (log / "map").mkdir()
    source = fixtures / "argoverse2/sensor/val" / AV2_LOG
    for name in ("city_SE3_egovehicle.feather", "calibration/egovehicle_SE3_sensor.feather",
                 "calibration/intrinsics.feather"):
        shutil.copyfile(source / name, log / name)
    (log / "map" / ("log_map_archive_%s____PIT_city_31785.json" % AV2_LOG)).write_text("{}")
    for camera in ("ring_front_center", "stereo_front_left"):
        (log / "sensors/cameras" / camera).mkdir(parents=True)
        for t in images:
            (log / "sensors/cameras" / camera / ("%d.jpg" % t)).write_bytes(b"")
    for options, cli_options in (({}, []), ({"camera": "all"}, ["--loader-option", "camera=all"])):
        out = tmp_path / ("plain_" + (options.get("camera") or "default"))
        manifest = convert(root, out, *cli_options)
        dataset = vobench.open(root, **options)
        assert dataset.name == "argoverse2"
        count = check_against_manifest(dataset, manifest, out)
        assert count == (1 if not options else 2)  # camera=all: one per camera folder of the log
    sequence = vobench.open(root).load(AV2_LOG)
    assert len(sequence) == 3 and sequence.tag("location") == "PIT"
    assert sequence.pose_interpolated.tolist() == [False, True, False]
    assert sequence.stamps_ns.tolist() == images[1:4]


def test_lyft_tables_in_nuscenes_schema(fixtures, tmp_path):
    root = fixtures / "nuscenes/schema_examples/lyft_v1.01-train_tables"
    cache = tmp_path / "cache"
    cache.mkdir()
    for keyframes in ("false", "true"):
        out = tmp_path / ("plain_" + keyframes)
        manifest = convert(root, out, "--loader-option", "cache_dir=%s" % cache, "--loader-option",
                           "keyframes_only=" + keyframes)
        dataset = vobench.open(root, cache_dir=cache, keyframes_only=keyframes == "true")
        assert dataset.name == "nuscenes"
        assert check_against_manifest(dataset, manifest, out) == 1
    sequence = dataset.load(dataset.ids[0])
    assert sequence.metadata == manifest["sequences"][0]["metadata"]
    assert {t["key"] for t in sequence.tags} >= {"location"}


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    out = tmp_path_factory.mktemp("synth") / "sample"
    run_cli("synth", "--out", out, "--clips", 1, "--frames", 6, "--size", "64x48", "--conditions",
            "day,night,rain,fog", "--jobs", 1)
    return out


def test_rendered_sample(sample, tmp_path):
    manifest = convert(sample, tmp_path / "plain")
    dataset = vobench.open(sample)
    assert dataset.name == "gta"
    assert check_against_manifest(dataset, manifest, tmp_path / "plain") == 4
    sequence = dataset.load(dataset.ids[0])
    image = sequence.read_image(0)
    assert image.shape == (48, 64, 3) and image.dtype == np.uint8
    assert sequence.tag("weather") is not None
    assert all(t["source"] == "capture_metadata" for t in sequence.tags)


@pytest.mark.parametrize("selection", [
    {"tags": {"weather": "rain"}},
    {"tags": ["time_of_day=night"]},
    {"ids": ["synth_fog_00", "synth_day_00"]},
    {"split": "test"},
    {"split": ["train"]},
])
def test_selection_matches_convert(sample, tmp_path, selection):
    options = []
    for key, value in selection.items():
        values = [value] if isinstance(value, str) else (value.items() if isinstance(value, dict) else value)
        for v in values:
            flag = {"tags": "--tag", "ids": "--sequence", "split": "--split"}[key]
            options += [flag, "%s=%s" % v if isinstance(v, tuple) else v]
    result = run_cli("convert", sample, "--out", tmp_path / "plain", *options, check=False)
    if result.returncode != 0:  # a selection of nothing: convert refuses (a usage error), and so does the view
        assert result.returncode == 2
        with pytest.raises(vobench.OptionError) as error:
            vobench.open(sample).sequences(**selection)
        assert "vo-bench convert: error: %s" % error.value in result.stderr
        return
    selected = [info.id for info in vobench.open(sample).sequences(**selection)]
    with open(tmp_path / "plain" / "manifest.json", encoding="utf-8") as f:
        assert selected == [s["id"] for s in json.load(f)["sequences"]]


def test_unknown_sequence_and_missing_root(sample, monkeypatch):
    # The command line's selection messages (--sequence is ids=, --tag tags=).
    with pytest.raises(vobench.OptionError, match="--sequence nope: no such sequence in ") as error:
        vobench.open(sample).sequences(ids="nope")
    assert error.value.keyword == "ids"
    with pytest.raises(vobench.OptionError, match="--split nope: no sequence of that split"):
        vobench.open(sample).sequences(split="nope")
    monkeypatch.delenv("VO_BENCH_KITTI_ROOT", raising=False)
    with pytest.raises(vobench.InputError, match="set VO_BENCH_KITTI_ROOT"):
        vobench.open("kitti")
    monkeypatch.setenv("VO_BENCH_GTA_ROOT", str(sample))
    assert vobench.open("gta").root == vobench.open(sample).root
    assert [d["name"] for d in vobench.dataset_loaders()][:2] == ["kitti", "kitti_raw"]
