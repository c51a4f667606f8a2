"""python/xvo_backend.py through real PyTorch, driven by `vo-bench run` over the 51 real KITTI 06 frames.

The model is the stand-in package tests/python/xvo_standin (XVO's interface;
outputs affine in the input's channel means, weights from the checkpoint),
its checkpoint saved by torch.save in the authors' dict layout, a StepLR
scheduler pickled in it. Everything the adapter computes is checked against
this file's own computation: the input tensor (crop, PIL's bicubic resize to
384x640 reimplemented in NumPy, channel order, value range) bit for bit, the
Euler and Fisher pose conversions (NumPy) and the trajectory vo-bench stores.
Then the bad inputs: model code that imports what is not installed, a
checkpoint that is not one, a scheduler checkpoint without --trust-checkpoint,
a model that returns the wrong shape.

Needs a Python with torch, torchvision, Pillow and NumPy (Debian's
python3-torch, python3-torchvision, python3-pil, python3-numpy live under
/usr/bin/python3): started by another Python, the test re-runs itself under
the first that has them. Without one, or without ../shared/fixtures, it exits
77, which CTest reports as skipped.
"""

import functools
import importlib.util
import json
import math
import os
import shutil
import sqlite3
import subprocess
import sys
import tempfile
import time
import unittest

HERE = os.path.dirname(os.path.abspath(__file__))
SOURCE = os.path.normpath(os.path.join(HERE, "..", ".."))
ADAPTER = os.path.join(SOURCE, "python", "xvo_backend.py")
STANDIN = os.path.join(HERE, "xvo_standin")
SKIP = 77
GREY_FRAMES = 11
NEEDED = ("torch", "torchvision", "PIL", "numpy")


def _has_modules(python):
    probe = "import importlib.util, sys; sys.exit(0 if all(importlib.util.find_spec(m) for m in %r) else 1)" % (NEEDED,)
    try:
        return subprocess.run([python, "-c", probe], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, timeout=60).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


def _interpreter_or_skip():
    if all(importlib.util.find_spec(m) for m in NEEDED):
        return
    if not os.environ.get("VO_BENCH_XVO_TEST_REEXEC"):
        candidates = ["/usr/bin/python3"] + [os.path.join(d, "python3") for d in os.environ.get("PATH", "").split(os.pathsep) if d]
        for candidate in candidates:
            if os.path.exists(candidate) and os.path.realpath(candidate) != os.path.realpath(sys.executable) \
                    and _has_modules(candidate):
                os.environ["VO_BENCH_XVO_TEST_REEXEC"] = "1"
                os.execv(candidate, [candidate, os.path.abspath(__file__)] + sys.argv[1:])
    print("skipped: no Python here has %s (Debian: apt install python3-torch python3-torchvision python3-pil "
          "python3-numpy)" % ", ".join(NEEDED))
    sys.exit(SKIP)


def _fixture_or_skip():
    fixtures = os.environ.get("VO_BENCH_FIXTURES") or os.path.join(SOURCE, "..", "shared", "fixtures")
    seq06 = os.path.join(fixtures, "kitti", "seq06_first51")
    if not os.path.isdir(seq06):
        print("skipped: %s is absent: the real-data check needs ../shared/fixtures" % seq06)
        sys.exit(SKIP)
    return seq06


# --------------------------------------------------------------------------
# The independent computation of the input: PIL's bicubic resampling (Pillow
# libImaging/Resample.c: separable, horizontal pass first, a = -0.5, support
# scaled by the downscale factor, weights normalised then rounded to 22-bit
# fixed point, each pass rounded and clipped to 8 bits), in NumPy.

PRECISION_BITS = 32 - 8 - 2


def _bicubic(x):
    a = -0.5
    x = abs(x)
    if x < 1.0:
        return ((a + 2.0) * x - (a + 3.0)) * x * x + 1
    if x < 2.0:
        return (((x - 5) * x + 8) * x - 4) * a
    return 0.0


@functools.lru_cache(maxsize=None)
def _taps(in_size, out_size):
    """PIL's fixed-point bicubic taps: (index, weight), each out_size x ksize (unused taps weigh 0)."""
    import numpy as np
    scale = in_size / out_size
    filterscale = max(scale, 1.0)
    support = 2.0 * filterscale
    ksize = int(math.ceil(support)) * 2 + 1
    index = np.zeros((out_size, ksize), dtype=np.intp)
    weight = np.zeros((out_size, ksize))
    for xx in range(out_size):
        center = (xx + 0.5) * scale
        xmin = max(int(center - support + 0.5), 0)
        count = min(int(center + support + 0.5), in_size) - xmin
        w = [_bicubic((x + xmin - center + 0.5) / filterscale) for x in range(count)]
        total = sum(w)
        w = [v / total for v in w] if total != 0 else w
        for x, v in enumerate(w):
            index[xx, x] = xmin + x
            weight[xx, x] = int(-0.5 + v * (1 << PRECISION_BITS)) if v < 0 else int(0.5 + v * (1 << PRECISION_BITS))
    return index, weight


def _resample(image, out_size, axis):
    """One pass along `axis` (0 rows, 1 columns) of an H x W x 3 image: sum of taps, rounded to 8 bits.

    Products of 8-bit values and 22-bit weights, and their sums, are integers
    below 2^53: float64 holds them exactly, as PIL's int32 arithmetic does.
    """
    import numpy as np
    index, weight = _taps(image.shape[axis], out_size)
    total = np.full(image.shape[:axis] + (out_size,) + image.shape[axis + 1:], float(1 << (PRECISION_BITS - 1)))
    for k in range(index.shape[1]):
        taken = np.take(image, index[:, k], axis=axis)
        total += taken * (weight[:, k][:, None, None] if axis == 0 else weight[:, k][None, :, None])
    return np.clip(np.floor(total / (1 << PRECISION_BITS)), 0, 255)


def expected_tensor(rgb):
    """The adapter's 3 x 384 x 640 float32 tensor for an H x W x 3 uint8 KITTI image."""
    import numpy as np
    crop = rgb[0:370, 284:284 + 658, :].astype(np.float64)
    both = _resample(_resample(crop, 640, axis=1), 384, axis=0)  # horizontal pass first, as PIL
    return (both.astype(np.uint8).astype(np.float32) / np.float32(255)).transpose(2, 0, 1)


def euler_rotation(rx, ry, rz):
    import numpy as np
    x, y, z = (math.radians(a) for a in (rx, ry, rz))
    rot_x = np.array([[1, 0, 0], [0, math.cos(x), -math.sin(x)], [0, math.sin(x), math.cos(x)]])
    rot_y = np.array([[math.cos(y), 0, math.sin(y)], [0, 1, 0], [-math.sin(y), 0, math.cos(y)]])
    rot_z = np.array([[math.cos(z), -math.sin(z), 0], [math.sin(z), math.cos(z), 0], [0, 0, 1]])
    return rot_z @ rot_y @ rot_x


def fisher_rotation(a9):
    import numpy as np
    u, _, vt = np.linalg.svd(np.asarray(a9, dtype=np.float64).reshape(3, 3))
    return u @ np.diag([1.0, 1.0, np.linalg.det(u @ vt)]) @ vt


# --------------------------------------------------------------------------

class XvoThroughTorch(unittest.TestCase):
    @classmethod
    def setUpClass(cls):
        import numpy as np
        import torch
        from PIL import Image
        cls.np, cls.torch = np, torch
        cls.vo_bench = os.environ.get("VO_BENCH_EXECUTABLE") or os.path.join(SOURCE, "build", "cli", "vo-bench")
        if not os.access(cls.vo_bench, os.X_OK):
            raise unittest.SkipTest("no vo-bench executable at %s (set VO_BENCH_EXECUTABLE)" % cls.vo_bench)
        cls.tmp = tempfile.mkdtemp(prefix="xvo_torch_")
        cls.seq06 = SEQ06
        # The grey fixture frames, and colour frames made from them with a
        # different function per channel, so that a channel swap shows.
        cls.grey = [np.asarray(Image.open(os.path.join(SEQ06, "image_l", "%06d.png" % i))) for i in range(51)]
        cls.colour = [np.stack((g, 255 - g, g // 2 + 64), axis=2).astype(np.uint8) for g in cls.grey]
        cls.colour_root = cls.kitti_layout("colour", 51, with_colour=True)
        # The grey fallback needs fewer frames to show (and the bad-input runs stop before any frame).
        cls.grey_root = cls.kitti_layout("grey", GREY_FRAMES, with_colour=False)

        # The checkpoint as the authors' main.py saves it.
        generator = torch.Generator().manual_seed(13)
        state = {
            "pose_weight": 0.05 * (torch.rand(6, 6, generator=generator, dtype=torch.float64) - 0.5),
            "pose_bias": torch.tensor([0.01, -0.02, 0.95, 0.05, 0.4, -0.03], dtype=torch.float64),
            "fisher_weight": 2.0 * (torch.rand(9, 6, generator=generator, dtype=torch.float64) - 0.5),
            "fisher_bias": 4.0 * torch.eye(3, dtype=torch.float64).reshape(9),
            "encoder.unused_head.weight": torch.zeros(2),  # an auxiliary weight the pose model does not have
        }
        cls.state = {k: v.numpy().copy() for k, v in state.items()}
        parameters = [torch.nn.Parameter(v.clone()) for v in state.values()]
        optimizer = torch.optim.SGD(parameters, lr=0.0005, momentum=0.9, nesterov=True)
        scheduler = torch.optim.lr_scheduler.StepLR(optimizer, step_size=1, gamma=0.99)
        cls.checkpoint = os.path.join(cls.tmp, "model_ep-149.pt")
        torch.save({"epoch": 149, "model_state_dict": state, "optimizer_state_dict": optimizer.state_dict(),
                    "loss": 0.01, "scheduler": scheduler}, cls.checkpoint)

    @classmethod
    def tearDownClass(cls):
        shutil.rmtree(cls.tmp, ignore_errors=True)

    @classmethod
    def kitti_layout(cls, name, frames, with_colour, sequences=("06",)):
        from PIL import Image
        root = os.path.join(cls.tmp, name)
        os.makedirs(os.path.join(root, "poses"))
        with open(os.path.join(SEQ06, "calib.txt")) as f:
            p0, p1 = [line.split() for line in f.read().splitlines()[:2]]
        with open(os.path.join(SEQ06, "poses.txt")) as f:
            poses = f.read().splitlines()[:frames]
        for sequence in sequences:
            folder = os.path.join(root, "sequences", sequence)
            os.makedirs(os.path.join(folder, "image_0"))
            if with_colour:
                os.makedirs(os.path.join(folder, "image_2"))
            for i in range(frames):
                # A copy: a link would resolve outside the dataset root, which vo-bench refuses.
                shutil.copyfile(os.path.join(SEQ06, "image_l", "%06d.png" % i),
                                os.path.join(folder, "image_0", "%06d.png" % i))
                if with_colour:
                    Image.fromarray(cls.colour[i], "RGB").save(os.path.join(folder, "image_2", "%06d.png" % i),
                                                              compress_level=1)
            with open(os.path.join(folder, "times.txt"), "w") as f:
                f.write("".join("%.6e\n" % (0.1 * i) for i in range(frames)))
            # Labelled P0..P3 as KITTI writes them; image_2 takes P0's projection
            # (the colour frames are made from image_0's), so its GT is the file's.
            with open(os.path.join(folder, "calib.txt"), "w") as f:
                for label, values in (("P0", p0), ("P1", p1), ("P2", p0), ("P3", p1)):
                    f.write("%s: %s\n" % (label, " ".join(values)))
            with open(os.path.join(root, "poses", sequence + ".txt"), "w") as f:
                f.write("\n".join(poses) + "\n")
        return root

    def manifest(self, name, *extra, code=STANDIN, checkpoint=None, trust=True):
        command = ["python3", ADAPTER, "--code", code, "--checkpoint", checkpoint or self.checkpoint, "--device", "cpu"]
        command += (["--trust-checkpoint"] if trust else []) + list(extra)
        path = os.path.join(self.tmp, name + ".json")
        with open(path, "w") as f:
            json.dump({"name": name, "kind": "process", "command": command, "translation": "metric",
                       "intrinsics": "none", "colour": True, "timeouts": {"frame_s": 60, "sequence_s": 600}}, f)
        return path

    def run_vo_bench(self, root, manifest, db, environment=None):
        env = dict(os.environ)
        env.pop("VO_BENCH_XVO_REEXEC", None)
        env.pop("XVO_TRUST_CHECKPOINT", None)
        env.update(environment or {})
        started = time.monotonic()
        result = subprocess.run([self.vo_bench, "run", "--dataset", root, "--method", manifest, "--db", db,
                                 "--log", db + ".log"], capture_output=True, text=True, env=env, timeout=600)
        result.elapsed = time.monotonic() - started
        result.log = ""
        if os.path.exists(db + ".log"):
            with open(db + ".log") as f:
                result.log = f.read()
        return result

    def stored(self, db):
        np = self.np
        with sqlite3.connect(db) as connection:
            rows = connection.execute("SELECT sequence_id, status, reason FROM sequences ORDER BY sequence_id").fetchall()
            blobs = dict(connection.execute("SELECT sequence_id, poses FROM trajectories WHERE kind = 'estimate'").fetchall())
        return rows, {k: np.frombuffer(v, dtype=np.float64).reshape(-1, 3, 4) for k, v in blobs.items()}

    def expected_outputs(self, frames):
        """Per pair: the stand-in's 6 pose and 9 Fisher numbers, from this file's own input tensors."""
        np = self.np
        tensors = [expected_tensor(frame) for frame in frames]
        means = [t.astype(np.float64).mean(axis=(1, 2)) for t in tensors]
        out = []
        for previous, current in zip(means[:-1], means[1:]):
            m = np.concatenate((previous, current))
            pose = (self.state["pose_weight"] @ m + self.state["pose_bias"]).astype(np.float32).astype(np.float64)
            a = (self.state["fisher_weight"] @ m + self.state["fisher_bias"]).astype(np.float32).astype(np.float64)
            out.append((pose, a))
        return tensors, out

    def chain(self, outputs, rotation):
        np = self.np
        poses = [np.eye(4)]
        for pose, a in outputs:
            step = np.eye(4)
            step[:3, :3] = euler_rotation(*pose[3:6]) if rotation == "euler" else fisher_rotation(a)
            step[:3, 3] = pose[:3]
            poses.append(poses[-1] @ step)
        return np.array([p[:3, :] for p in poses])

    def check_run(self, root, frames, rotation, colour, dumped_calls):
        np = self.np
        dump = tempfile.mkdtemp(dir=self.tmp)
        db = os.path.join(self.tmp, "%s_%s.db" % (rotation, "colour" if colour else "grey"))
        result = self.run_vo_bench(root, self.manifest("xvo_standin_" + rotation, "--rotation", rotation), db,
                                   {"XVO_STANDIN_DUMP": dump,
                                    "XVO_STANDIN_DUMP_CALLS": ",".join(str(c) for c in dumped_calls)})
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertIn("1 scored, 0 failed", result.stdout + result.stderr)
        print("%s run (%s input): %.1f s for %d frames" % (rotation, "colour" if colour else "grey", result.elapsed,
                                                          len(frames)), file=sys.stderr)

        # The flow configuration came from the adapter's folder, not the authors' machine.
        with open(os.path.join(dump, "config.json")) as f:
            config = json.load(f)
        self.assertEqual(config["path"], os.path.join(SOURCE, "python", "xvo_config", "data", "kitti.yaml"))
        self.assertEqual((config["flow_multiplier"], config["deform_bias"], config["upfeat_ch"]), (1.0, True, [16] * 4))
        self.assertFalse(config["multi_modal"])
        self.assertIn("params.par.pretrained_flownet_path /data/lei/DeepVO/FlowNet_checkpoints/MaskFlownet has no "
                      "kitti.yaml", result.log)
        self.assertIn("ignoring 1 checkpoint weights the pose model does not use, e.g. encoder.unused_head.weight",
                      result.log)

        # The exact input tensors: channels (previous R, G, B, current R, G, B), [0, 1].
        tensors, outputs = self.expected_outputs(frames)
        for call in dumped_calls:
            got = np.load(os.path.join(dump, "input_%02d.npy" % call))
            self.assertEqual(got.shape, (6, 384, 640))
            self.assertEqual(got.dtype, np.float32)
            self.assertTrue(np.array_equal(got[:3], tensors[call]), "pair %d, previous image" % call)
            self.assertTrue(np.array_equal(got[3:], tensors[call + 1]), "pair %d, current image" % call)
            self.assertGreaterEqual(got.min(), 0.0)
            self.assertLessEqual(got.max(), 1.0)
            if colour:  # the three channels differ, in the order the frames were made
                self.assertFalse(np.array_equal(got[0], got[2]))
            else:
                self.assertTrue(np.array_equal(got[0], got[1]) and np.array_equal(got[1], got[2]))

        rows, estimates = self.stored(db)
        self.assertEqual(rows, [("06", "ok", "")])
        expected = self.chain(outputs, rotation)
        self.assertEqual(estimates["06"].shape, (len(frames), 3, 4))
        difference = np.abs(estimates["06"] - expected).max()
        self.assertLess(difference, 1e-9, "stored trajectory vs this test's chain: %g" % difference)
        return result

    def test_colour_frames_with_euler_rotation(self):
        result = self.check_run(self.colour_root, self.colour, "euler", colour=True, dumped_calls=(0, 24, 49))
        self.assertNotIn("colour_fallback", result.stdout + result.stderr)
        self.assertNotIn("serving the grey", result.stdout + result.stderr)

    def test_grey_fallback_with_fisher_rotation(self):
        grey_rgb = [self.np.stack((g, g, g), axis=2) for g in self.grey[:GREY_FRAMES]]
        result = self.check_run(self.grey_root, grey_rgb, "fisher", colour=False, dumped_calls=(0, GREY_FRAMES - 2))
        self.assertIn("06: the method wants colour images but %s does not exist; serving the grey image_0 images"
                      % os.path.join(self.grey_root, "sequences", "06", "image_2"), result.stdout + result.stderr)
        self.assertIn("is a L image, not RGB: converted to RGB", result.log)

    # ----------------------------------------------------------------------
    # Bad input: one line each, before any work or costing one sequence.

    def log_lines(self, db):
        with open(db + ".log") as f:
            return f.read().splitlines()

    def assert_stops_before_any_work(self, manifest, expected, db=None):
        db = db or os.path.join(self.tmp, "bad_%d.db" % len(os.listdir(self.tmp)))
        result = self.run_vo_bench(self.grey_root, manifest, db)
        output = result.stdout + result.stderr
        self.assertEqual(result.returncode, 1, output)
        self.assertFalse(os.path.exists(db), "no store is written before any work")
        lines = [line for line in output.splitlines() if "did not start" in line]
        self.assertEqual(len(lines), 1, output)
        self.assertIn(expected, lines[0])
        self.assertNotIn("Traceback", output + result.log)
        return lines[0]

    def test_model_code_whose_imports_are_missing(self):
        code = os.path.join(self.tmp, "incomplete_xvo")
        shutil.copytree(STANDIN, code)
        with open(os.path.join(code, "model", "__init__.py"), "a") as f:
            f.write("from .depthmodel import *  # noqa\n")
        with open(os.path.join(code, "model", "depthmodel.py"), "w") as f:
            f.write("import torch\nfrom mmcv.runner import load_checkpoint\nfrom .depthmit import mit_b4\n"
                    "from timm.models.vision_transformer import _create_vision_transformer\n")
        db = os.path.join(self.tmp, "incomplete.db")
        line = self.assert_stops_before_any_work(self.manifest("incomplete", code=code),
                                                 "cannot import mmcv, .depthmit, timm, which the model code needs",
                                                 db=db)
        log = [entry for entry in self.log_lines(db) if "which the model code needs" in entry]
        self.assertEqual(len(log), 1)
        self.assertIn("mmcv from model/depthmodel.py: install mmcv-full (the XVO README pins 1.7.2)", log[0])
        self.assertIn(".depthmit from model/depthmodel.py: not in the code folder", log[0])
        self.assertIn("timm from model/depthmodel.py: install timm", log[0])

    def test_model_code_missing(self):
        code = os.path.join(self.tmp, "no_model")
        os.makedirs(code)
        self.assert_stops_before_any_work(self.manifest("no_model", code=code),
                                          "--code %s has no model/__init__.py" % code)

    def test_model_constructor_failure_is_one_line(self):
        code = os.path.join(self.tmp, "broken_constructor")
        shutil.copytree(STANDIN, code)
        with open(os.path.join(code, "params.py"), "a") as f:
            f.write("del par.pretrained_flownet_path\n")  # the encoder then fails on the missing attribute
        line = self.assert_stops_before_any_work(self.manifest("broken", code=code),
                                                 "building VOModel() from --code %s failed: AttributeError" % code)
        self.assertIn("(at model/flownet.py:", line)

    def test_checkpoint_that_is_not_a_checkpoint(self):
        path = os.path.join(self.tmp, "notes.pt")
        with open(path, "w") as f:
            f.write("not a checkpoint\n")
        self.assert_stops_before_any_work(self.manifest("not_checkpoint", checkpoint=path),
                                          "--checkpoint %s is not a PyTorch checkpoint" % path)

    def test_scheduler_checkpoint_needs_the_trust_flag(self):
        line = self.assert_stops_before_any_work(
            self.manifest("untrusted", trust=False),
            "--checkpoint %s holds pickled Python objects besides tensors" % self.checkpoint)
        self.assertNotIn("XVO_TRUST_CHECKPOINT", os.environ)
        self.assertIn("weights_only=True", line)

    def test_wrong_output_shape_costs_only_that_sequence(self):
        root = self.kitti_layout("two_sequences", 11, with_colour=False, sequences=("06", "07"))
        db = os.path.join(self.tmp, "wrong_shape.db")
        marker = os.path.join(self.tmp, "wrong_shape_once")
        open(marker, "w").close()
        result = self.run_vo_bench(root, self.manifest("wrong_shape"), db, {"XVO_STANDIN_BAD_POSE_ONCE": marker})
        self.assertEqual(result.returncode, 0, result.stdout + result.stderr)
        self.assertIn("1 scored, 1 failed", result.stdout + result.stderr)
        rows, estimates = self.stored(db)
        self.assertEqual([r[:2] for r in rows], [("06", "failed"), ("07", "ok")])
        self.assertEqual(len(rows[0][2].splitlines()), 1)
        self.assertIn("frame 1: ValueError: VOModel returned a pose output of shape (1, 7); expected 6 numbers", rows[0][2])
        self.assertEqual(estimates["07"].shape, (11, 3, 4))


if __name__ == "__main__":
    _interpreter_or_skip()
    SEQ06 = _fixture_or_skip()
    unittest.main(verbosity=2)
