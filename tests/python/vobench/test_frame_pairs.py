"""vobench.FramePairs: consecutive frames with the relative GT pose and intrinsics, as a
map-style dataset; with torch.utils.data.DataLoader when torch is installed; and `import vobench`
never imports torch."""

import os
import subprocess
import sys

import numpy as np
import pytest

import vobench
from conftest import run_cli


@pytest.fixture(scope="module")
def sample(tmp_path_factory):
    out = tmp_path_factory.mktemp("pairs") / "sample"
    run_cli("synth", "--out", out, "--clips", 1, "--frames", 5, "--size", "48x32", "--conditions", "day,night",
            "--jobs", 1)
    return vobench.open(out)


def test_pairs_hold_relative_pose_intrinsics_and_images(sample):
    pairs = vobench.FramePairs(sample, pose_dtype=np.float64)
    assert len(pairs) == 2 * 4
    for k in range(len(pairs)):
        item = pairs[k]
        sequence = sample.load(item["sequence"])
        i, j = item["frames"]
        assert j == i + 1 and item["dataset"] == "gta"
        # Checked here against the per-frame poses with NumPy: T_rel = T_i^-1 T_j.
        expected = np.linalg.inv(sequence.poses[i]) @ sequence.poses[j]
        assert np.abs(item["T_rel"] - expected).max() < 1e-12
        assert np.array_equal(item["K"], sequence.intrinsics)
        assert item["t_ns"].tolist() == sequence.stamps_ns[[i, j]].tolist()
        assert np.array_equal(item["image0"], sequence.read_image(i))
        assert item["image1"].shape == (32, 48, 3)
    assert np.array_equal(pairs[-1]["frames"], [3, 4])
    with pytest.raises(IndexError):
        pairs[len(pairs)]


def test_selection_stride_and_paths(sample):
    night = vobench.FramePairs(sample, tags={"time_of_day": "night"}, stride=2, read_images=False)
    assert len(night) == 3 and {night[k]["sequence"] for k in range(3)} == {"synth_night_00"}
    assert night[0]["image0"].endswith(".jpg") and night[0]["T_rel"].dtype == np.float32
    one = vobench.FramePairs(sample.load("synth_day_00"), color="gray")
    assert one[0]["image0"].shape == (32, 48)
    with pytest.raises(ValueError):
        vobench.FramePairs(sample, stride=0)
    with pytest.raises(TypeError):
        vobench.FramePairs(sample.load("synth_day_00"), split="test")


def test_import_does_not_import_torch():
    code = "import sys, vobench; vobench.FramePairs; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, env=dict(os.environ),
                         check=True)
    assert out.stdout.strip() == "False"


def test_dataloader(sample):
    torch = pytest.importorskip("torch")
    from torch.utils.data import DataLoader

    pairs = vobench.FramePairs(sample)
    loader = DataLoader(pairs, batch_size=3, shuffle=False, num_workers=2)
    seen = 0
    for batch in loader:
        n = batch["T_rel"].shape[0]
        assert batch["T_rel"].shape == (n, 4, 4) and batch["T_rel"].dtype == torch.float32
        assert batch["image0"].shape == (n, 32, 48, 3) and batch["image0"].dtype == torch.uint8
        assert batch["K"].shape == (n, 3, 3)
        for b in range(n):
            item = pairs[seen + b]
            assert np.array_equal(batch["T_rel"][b].numpy(), item["T_rel"])
            assert batch["sequence"][b] == item["sequence"]
        seen += n
    assert seen == len(pairs)
