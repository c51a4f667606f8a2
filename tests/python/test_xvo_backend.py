"""Tests of python/xvo_backend.py that need neither PyTorch nor model weights.

The conversion of the model's outputs to T_(i-1,i), the set-up checks and
their messages, and the protocol with a fake model object in place of the
torch model. The torch path itself (TorchXVOModel) is not exercised here.
"""

import json
import math
import os
import shutil
import subprocess
import sys
import tempfile
import unittest

PYTHON_DIR = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "python")
ADAPTER = os.path.join(PYTHON_DIR, "xvo_backend.py")
sys.path.insert(0, PYTHON_DIR)

import xvo_backend as z  # noqa: E402

COS10 = 0.984807753012208    # cos(10 deg)
SIN10 = 0.17364817766693033  # sin(10 deg)


class Assertions(unittest.TestCase):
    def assertMatrixAlmostEqual(self, actual, expected, places=12):
        self.assertEqual(len(actual), len(expected))
        for row_a, row_e in zip(actual, expected):
            self.assertEqual(len(row_a), len(row_e))
            for a, e in zip(row_a, row_e):
                self.assertAlmostEqual(a, e, places=places, msg="%r != %r" % (actual, expected))

    def assertRotation(self, r):
        rtr = z.matmul3([list(col) for col in zip(*r)], r)
        self.assertMatrixAlmostEqual(rtr, [[1, 0, 0], [0, 1, 0], [0, 0, 1]], places=10)
        det = (r[0][0] * (r[1][1] * r[2][2] - r[1][2] * r[2][1]) - r[0][1] * (r[1][0] * r[2][2] - r[1][2] * r[2][0])
               + r[0][2] * (r[1][0] * r[2][1] - r[1][1] * r[2][0]))
        self.assertAlmostEqual(det, 1.0, places=10)


class EulerConversion(Assertions):
    def test_zero_output_is_identity(self):
        self.assertMatrixAlmostEqual(z.xvo_output_to_pose([0, 0, 0, 0, 0, 0]),
                                     [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 0]])

    def test_forward_translation_is_plus_z(self):
        self.assertMatrixAlmostEqual(z.xvo_output_to_pose([0, 0, 1.25, 0, 0, 0]),
                                     [[1, 0, 0, 0], [0, 1, 0, 0], [0, 0, 1, 1.25]])

    def test_translation_components_keep_their_axes(self):
        pose = z.xvo_output_to_pose([0.1, -0.02, 0.9, 0, 0, 0])
        self.assertEqual([row[3] for row in pose], [0.1, -0.02, 0.9])

    def test_plus_ten_degrees_about_y_is_a_right_turn(self):
        # ry = +10 deg: R = Ry(10 deg) about the camera's y (down) axis.
        pose = z.xvo_output_to_pose([0, 0, 0, 0, 10, 0])
        self.assertMatrixAlmostEqual(pose, [[COS10, 0, SIN10, 0], [0, 1, 0, 0], [-SIN10, 0, COS10, 0]])
        # The new camera's optical axis (third column) in the previous camera's
        # axes points to +x, i.e. to the right: a clockwise turn seen from above.
        self.assertGreater(pose[0][2], 0.0)

    def test_angles_are_degrees_about_x_and_z_too(self):
        self.assertMatrixAlmostEqual(z.xvo_output_to_pose([0, 0, 0, 10, 0, 0]),
                                     [[1, 0, 0, 0], [0, COS10, -SIN10, 0], [0, SIN10, COS10, 0]])
        self.assertMatrixAlmostEqual(z.xvo_output_to_pose([0, 0, 0, 0, 0, 10]),
                                     [[COS10, -SIN10, 0, 0], [SIN10, COS10, 0, 0], [0, 0, 1, 0]])

    def test_composition_order_is_z_y_x(self):
        # Rz(90) Rx(90) = [[0,0,1],[1,0,0],[0,1,0]]; Rx(90) Rz(90) would be [[0,-1,0],[0,0,-1],[1,0,0]].
        self.assertMatrixAlmostEqual(z.euler_degrees_to_rotation(90, 0, 90), [[0, 0, 1], [1, 0, 0], [0, 1, 0]])
        # Rz(90) Ry(90) = [[0,-1,0],[0,0,1],[-1,0,0]]
        self.assertMatrixAlmostEqual(z.euler_degrees_to_rotation(0, 90, 90), [[0, -1, 0], [0, 0, 1], [-1, 0, 0]])

    def test_wrong_output_length_is_an_error(self):
        with self.assertRaises(ValueError):
            z.xvo_output_to_pose([0, 0, 1])
        with self.assertRaises(ValueError):
            z.xvo_output_to_pose([0] * 6, rotation="quaternion")


class FisherConversion(Assertions):
    def test_scaled_rotation_projects_to_itself(self):
        ry10 = [[COS10, 0, SIN10], [0, 1, 0], [-SIN10, 0, COS10]]
        a = [5.0 * x for row in ry10 for x in row]
        pose = z.xvo_output_to_pose([0, 0, 0.8, 0, 0, 0], a, rotation="fisher")
        self.assertMatrixAlmostEqual(pose, [ry10[0] + [0], ry10[1] + [0], ry10[2] + [0.8]])

    def test_polar_factor_is_recovered(self):
        r0 = z.matmul3(z.rot_z(0.3), z.matmul3(z.rot_y(-1.1), z.rot_x(2.0)))
        spd = [[2.0, 0.3, 0.1], [0.3, 1.0, 0.2], [0.1, 0.2, 0.7]]
        self.assertMatrixAlmostEqual(z.nearest_rotation(z.matmul3(r0, [[3, 0, 0], [0, 1.5, 0], [0, 0, 0.2]])), r0)
        self.assertMatrixAlmostEqual(z.nearest_rotation(z.matmul3(spd, r0)), r0)

    def test_reflection_gets_the_sign_fix(self):
        # A matrix of determinant < 0: the projection stays in SO(3), flipping the weakest direction.
        r = z.nearest_rotation([2, 0, 0, 0, 1, 0, 0, 0, -0.5])
        self.assertMatrixAlmostEqual(r, [[1, 0, 0], [0, 1, 0], [0, 0, 1]])

    def test_arbitrary_matrix_gives_the_best_rotation(self):
        import random
        rng = random.Random(3)
        for _ in range(20):
            a = [[rng.uniform(-1, 1) for _ in range(3)] for _ in range(3)]
            r = z.nearest_rotation(a)
            self.assertRotation(r)
            score = sum(r[i][j] * a[i][j] for i in range(3) for j in range(3))
            for _ in range(50):
                q = z.euler_degrees_to_rotation(rng.uniform(-180, 180), rng.uniform(-90, 90), rng.uniform(-180, 180))
                self.assertGreaterEqual(score + 1e-12, sum(q[i][j] * a[i][j] for i in range(3) for j in range(3)))

    def test_fisher_needs_nine_numbers(self):
        with self.assertRaises(ValueError):
            z.xvo_output_to_pose([0] * 6, None, rotation="fisher")


class Crop(unittest.TestCase):
    def test_kitti_sizes_get_the_authors_crop_in_auto(self):
        for w, h in ((1241, 376), (1226, 370), (1242, 375)):
            self.assertEqual(z.crop_box(w, h, "auto"), (284, 0, 658, 370))

    def test_other_sizes_are_not_cropped_in_auto(self):
        self.assertIsNone(z.crop_box(1600, 900, "auto"))
        self.assertIsNone(z.crop_box(640, 480, "auto"))
        self.assertIsNone(z.crop_box(1241, 376, "none"))

    def test_forced_kitti_crop_on_a_small_image_is_an_error(self):
        with self.assertRaises(ValueError):
            z.crop_box(640, 480, "kitti")


class SetUpChecks(unittest.TestCase):
    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.code = os.path.join(self.tmp.name, "XVO")
        os.makedirs(os.path.join(self.code, "model"))
        with open(os.path.join(self.code, "model", "__init__.py"), "w") as f:
            f.write("raise RuntimeError('the fake model package must not be imported without torch')\n")
        self.checkpoint = os.path.join(self.tmp.name, "xvo.pt")
        import zipfile
        with zipfile.ZipFile(self.checkpoint, "w") as f:  # the container torch.save writes; nothing loads it here
            f.writestr("xvo/data.pkl", b"")

    def test_a_file_that_is_no_checkpoint_is_named_before_torch_is_looked_for(self):
        text = os.path.join(self.tmp.name, "notes.pt")
        with open(text, "w") as f:
            f.write("not a real checkpoint")
        r = self.run_adapter("--code", self.code, "--checkpoint", text, "--python", "/nonexistent/python3")
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stderr.strip(), "xvo_backend: --checkpoint %s is not a PyTorch checkpoint (neither the zip "
                         "archive torch.save writes nor an older pickle)" % text)

    def message(self, code, checkpoint):
        with self.assertRaises(z.AdapterError) as caught:
            z.check_paths(code, checkpoint)
        return str(caught.exception)

    def test_missing_code_folder_is_named(self):
        missing = os.path.join(self.tmp.name, "nowhere")
        m = self.message(missing, self.checkpoint)
        self.assertIn("--code " + missing + " does not exist", m)
        self.assertIn("ZEROVO_CODE", m)

    def test_relative_path_says_where_it_was_looked_for(self):
        m = self.message("no-such-XVO-folder", self.checkpoint)
        self.assertIn("--code no-such-XVO-folder (relative to %s; give an absolute path) does not exist" % os.getcwd(), m)

    def test_code_folder_without_model_package_is_named(self):
        m = self.message(self.tmp.name, self.checkpoint)
        self.assertIn("has no model/__init__.py", m)
        self.assertIn("ZEROVO_CODE", m)

    def test_missing_checkpoint_is_named(self):
        missing = os.path.join(self.tmp.name, "nothing.pt")
        m = self.message(self.code, missing)
        self.assertIn("--checkpoint " + missing + " does not exist", m)
        self.assertIn("ZEROVO_CHECKPOINT", m)

    def test_folder_given_as_checkpoint_is_named(self):
        m = self.message(self.code, self.code)
        self.assertIn("is not a file", m)

    def run_adapter(self, *args):
        return subprocess.run([sys.executable, ADAPTER] + list(args), input='{"type":"hello","protocol":1}\n',
                              capture_output=True, text=True, timeout=60)

    def test_adapter_exits_before_the_handshake_when_code_is_missing(self):
        missing = os.path.join(self.tmp.name, "nowhere")
        r = self.run_adapter("--code", missing, "--checkpoint", self.checkpoint)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stdout, "")  # no hello reply
        self.assertIn("xvo_backend: --code " + missing + " does not exist", r.stderr)
        self.assertEqual(len(r.stderr.strip().splitlines()), 1)  # vo-bench shows the last stderr line

    def test_adapter_exits_before_the_handshake_when_checkpoint_is_missing(self):
        missing = os.path.join(self.tmp.name, "nothing.pt")
        r = self.run_adapter("--code", self.code, "--checkpoint", missing)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stdout, "")
        self.assertIn("--checkpoint " + missing + " does not exist", r.stderr)

    def fake_python(self, name, has_torch):
        """An executable that answers the adapter's torch probe with yes or no."""
        path = os.path.join(self.tmp.name, name)
        with open(path, "w") as f:
            f.write("#!/bin/sh\nexit %d\n" % (0 if has_torch else 1))
        os.chmod(path, 0o755)
        return path

    def test_adapter_names_a_python_without_pytorch(self):
        no_torch = self.fake_python("python3", False)
        r = self.run_adapter("--code", self.code, "--checkpoint", self.checkpoint, "--python", no_torch)
        self.assertEqual(r.returncode, 2)
        self.assertEqual(r.stdout, "")
        self.assertEqual(r.stderr.strip(), "xvo_backend: --python %s cannot import torch (or does not run); give a "
                         "Python that has PyTorch (Debian: /usr/bin/python3 with python3-torch, python3-torchvision, "
                         "python3-pil)" % no_torch)
        self.assertNotIn("fake model package", r.stderr)  # torch is looked for before the model code is imported

    def test_the_first_candidate_with_torch_is_chosen(self):
        without, with_torch = self.fake_python("a", False), self.fake_python("b", True)
        self.assertEqual(z.find_torch_interpreter([without, with_torch]), with_torch)
        self.assertIsNone(z.find_torch_interpreter([without, os.path.join(self.tmp.name, "missing")]))

    def test_candidates_are_this_python_debians_and_path(self):
        folder = os.path.join(self.tmp.name, "bin")
        os.makedirs(folder)
        on_path = os.path.join(folder, "python3")
        shutil.copy(self.fake_python("p", True), on_path)
        candidates = z.interpreter_candidates(path=folder)
        self.assertEqual(candidates[0], sys.executable)
        self.assertIn(on_path, candidates)
        if os.path.exists("/usr/bin/python3") and os.path.realpath("/usr/bin/python3") != os.path.realpath(sys.executable):
            self.assertEqual(candidates[1], "/usr/bin/python3")
        self.assertEqual(z.interpreter_candidates("/opt/py/bin/python3"), ["/opt/py/bin/python3"])

    def test_usage_error_without_arguments(self):
        r = self.run_adapter()
        self.assertEqual(r.returncode, 2)
        self.assertIn("--code", r.stderr)


class ModelRequirements(unittest.TestCase):
    """What `import model` would need, found from the package's sources without importing them."""

    def setUp(self):
        self.tmp = tempfile.TemporaryDirectory()
        self.addCleanup(self.tmp.cleanup)
        self.code = self.tmp.name

    def write(self, relative, text):
        path = os.path.join(self.code, relative)
        os.makedirs(os.path.dirname(path), exist_ok=True)
        with open(path, "w") as f:
            f.write(text)

    def test_follows_the_package_and_names_what_is_missing_with_its_importer(self):
        # The import structure of XVO at its head (h2xlab/XVO @7ed9bf4), with
        # module names that no Python here has in place of timm, mmcv, ...
        self.write("params.py", "from argo2_logs_map import argo2_test_logs_map\n")
        self.write("argo2_logs_map.py", "argo2_test_logs_map = {}\n")
        self.write("model/__init__.py", "from .flownet import *\nfrom .vomodel import *\nfrom .depthmodel import *\n")
        self.write("model/flownet.py", "import os\nfrom params import par\nfrom .MaskFlownet import *\n")
        self.write("model/MaskFlownet.py", "import math\nfrom .correlation_package.correlation import Correlation\n")
        self.write("model/correlation_package/correlation.py", "import vo_bench_absent_correlation_cuda\n")
        self.write("model/vomodel.py", "import json\nfrom fisher.fisher_utils import vmf_loss\n"
                   "from vo_bench_absent_timm.models import x\n"
                   "def later():\n    import vo_bench_absent_inside_function\n"
                   "try:\n    import vo_bench_absent_optional\nexcept ImportError:\n    pass\n")
        self.write("fisher/fisher_utils.py", "import sys\nimport torch_norm_factor\n")
        self.write("fisher/torch_norm_factor.py", "import vo_bench_absent_pytorch3d.transforms\n")
        self.write("model/depthmodel.py", "from .depthmit import mit_b4\n")
        self.assertEqual(sorted(z.missing_model_requirements(self.code)), sorted([
            ("vo_bench_absent_correlation_cuda", os.path.join("model", "correlation_package", "correlation.py")),
            ("vo_bench_absent_timm", os.path.join("model", "vomodel.py")),
            ("vo_bench_absent_pytorch3d", os.path.join("fisher", "torch_norm_factor.py")),
            (".depthmit", os.path.join("model", "depthmodel.py")),
        ]))

    def test_known_modules_get_what_provides_them_in_one_line(self):
        self.write("model/__init__.py", "import timm\nimport mmcv\nimport correlation_cuda\nimport pytorch3d\n")
        missing = [m for m, _ in z.missing_model_requirements(self.code)]
        if not {"timm", "mmcv", "correlation_cuda", "pytorch3d"} <= set(missing):
            self.skipTest("this Python has one of timm, mmcv, correlation_cuda, pytorch3d")
        with self.assertRaises(z.AdapterError) as caught:
            z.check_requirements(self.code)
        message = str(caught.exception)
        self.assertEqual(len(message.splitlines()), 1)
        self.assertTrue(message.startswith("%s cannot import timm, mmcv, correlation_cuda, pytorch3d" % sys.executable),
                        message)
        self.assertIn("which the model code needs (in %s: " % self.code, message)
        self.assertIn("timm from model/__init__.py: install timm (the XVO README pins 1.0.16)", message)
        self.assertIn("correlation_cuda from model/__init__.py: the CUDA correlation extension", message)
        self.assertIn("mmcv from model/__init__.py: install mmcv-full", message)
        self.assertIn("pytorch3d from model/__init__.py: install pytorch3d", message)

    def test_a_complete_package_passes(self):
        self.write("model/__init__.py", "import os\nfrom . import vomodel\n")
        self.write("model/vomodel.py", "import math\n")
        self.assertEqual(z.missing_model_requirements(self.code), [])


class InterfaceAndCheckpointChecks(unittest.TestCase):
    def test_xvo_forward_passes_and_zerovo_forward_is_named(self):
        class Xvo:
            def forward(self, x):
                return x

        class ZeroVo:
            def forward(self, x, intrs, intrs_map, depth_map0, depth_map1, depth_3d, text_features):
                return x

        z.check_forward_signature(Xvo)
        with self.assertRaises(z.AdapterError) as caught:
            z.check_forward_signature(ZeroVo)
        self.assertIn("VOModel.forward(x, intrs, intrs_map, depth_map0, depth_map1, depth_3d, text_features) takes "
                      "more than the image pair", str(caught.exception))

    def test_checkpoint_containers(self):
        with tempfile.TemporaryDirectory() as tmp:
            archive, legacy, text = (os.path.join(tmp, n) for n in ("a.pt", "b.pt", "c.pt"))
            import zipfile
            with zipfile.ZipFile(archive, "w") as f:
                f.writestr("archive/data.pkl", b"")
            with open(legacy, "wb") as f:
                f.write(b"\x80\x02\x8a\x0al\xfc\x9cF\xf9 j\xa8P\x19.")
            with open(text, "w") as f:
                f.write("not a checkpoint")
            self.assertEqual([z.checkpoint_container(p) for p in (archive, legacy, text)], ["zip", "pickle", None])


class FakeModel:
    """Stands in for TorchXVOModel: a fixed +10 deg turn and 1 m forward per pair."""

    def __init__(self):
        self.calls = []

    def predict(self, previous_path, current_path, box):
        self.calls.append((previous_path, current_path, box))
        pose6 = [0.0, 0.0, 1.0, 0.0, 10.0, 0.0]
        fisher9 = [COS10, 0.0, SIN10, 0.0, 1.0, 0.0, -SIN10, 0.0, COS10]
        return pose6, fisher9


class BackendWithFakeModel(Assertions):
    def make(self, *extra):
        class Backend(z.XVOBackend):
            def load_model(self, options):
                return FakeModel()
        tmp = tempfile.TemporaryDirectory()
        self.addCleanup(tmp.cleanup)
        code = os.path.join(tmp.name, "code")
        os.makedirs(os.path.join(code, "model"))
        open(os.path.join(code, "model", "__init__.py"), "w").close()
        checkpoint = os.path.join(tmp.name, "c.pt")
        open(checkpoint, "w").close()
        return Backend("--code", code, "--checkpoint", checkpoint, *extra)

    def test_pairs_previous_and_current_frames(self):
        b = self.make()
        b.begin({"id": "06", "width": 1226, "height": 370, "rate_hz": 10, "camera": None})
        self.assertIsNone(b.step("/d/0.png", 0))
        pose = b.step("/d/1.png", 100)
        b.step("/d/2.png", 200)
        self.assertEqual(b.model.calls, [("/d/0.png", "/d/1.png", (284, 0, 658, 370)),
                                         ("/d/1.png", "/d/2.png", (284, 0, 658, 370))])
        self.assertMatrixAlmostEqual(pose, [[COS10, 0, SIN10, 0], [0, 1, 0, 0], [-SIN10, 0, COS10, 1.0]])

    def test_a_new_sequence_starts_without_a_previous_frame(self):
        b = self.make("--rotation", "fisher")
        b.begin({"id": "a", "width": 640, "height": 480, "rate_hz": 10, "camera": None})
        b.step("/a/0.png", 0)
        b.step("/a/1.png", 1)
        b.begin({"id": "b", "width": 640, "height": 480, "rate_hz": 10, "camera": None})
        self.assertIsNone(b.step("/b/0.png", 0))
        pose = b.step("/b/1.png", 1)
        self.assertEqual(b.model.calls[-1], ("/b/0.png", "/b/1.png", None))
        self.assertMatrixAlmostEqual(pose, [[COS10, 0, SIN10, 0], [0, 1, 0, 0], [-SIN10, 0, COS10, 1.0]])


PROTOCOL_DRIVER = r"""
import sys
sys.path.insert(0, sys.argv[1])
import xvo_backend as z
import vo_bench_backend as vb

class Fake:
    def predict(self, previous, current, box):
        print("fake predict", previous, current, box)  # goes to stderr, never to the protocol
        return [0.0, 0.0, 1.0, 0.0, 10.0, 0.0], None

class Backend(z.XVOBackend):
    def load_model(self, options):
        return Fake()

vb.run(Backend, sys.argv[2:])
"""


class ProtocolEndToEnd(Assertions):
    def test_handshake_and_poses_over_stdin_stdout(self):
        with tempfile.TemporaryDirectory() as tmp:
            code = os.path.join(tmp, "code")
            os.makedirs(os.path.join(code, "model"))
            open(os.path.join(code, "model", "__init__.py"), "w").close()
            checkpoint = os.path.join(tmp, "c.pt")
            open(checkpoint, "w").close()
            messages = [
                {"type": "hello", "protocol": 1, "host": "vo-bench"},
                {"type": "sequence_begin", "id": "06", "width": 1241, "height": 376, "rate_hz": 10, "camera": None},
                {"type": "frame", "index": 0, "t_ns": 0, "image_path": "/d/000000.png"},
                {"type": "frame", "index": 1, "t_ns": 100000000, "image_path": "/d/000001.png"},
                {"type": "frame", "index": 2, "t_ns": 200000000, "image_path": "/d/000002.png"},
                {"type": "sequence_end"},
                {"type": "bye"},
            ]
            r = subprocess.run([sys.executable, "-c", PROTOCOL_DRIVER, PYTHON_DIR, "--code", code,
                                "--checkpoint", checkpoint],
                               input="".join(json.dumps(m) + "\n" for m in messages),
                               capture_output=True, text=True, timeout=60)
        self.assertEqual(r.returncode, 0, r.stderr)
        replies = [json.loads(line) for line in r.stdout.splitlines() if line.strip()]
        self.assertEqual(replies[0], {"type": "hello", "protocol": 1, "name": "xvo", "translation": "metric"})
        self.assertEqual(replies[1], {"type": "pose", "index": 0, "T": None})
        expected = [COS10, 0, SIN10, 0, 0, 1, 0, 0, -SIN10, 0, COS10, 1.0]
        for reply, index in zip(replies[2:], (1, 2)):
            self.assertEqual(reply["type"], "pose")
            self.assertEqual(reply["index"], index)
            for a, e in zip(reply["T"], expected):
                self.assertAlmostEqual(a, e, places=12)
        self.assertEqual(len(replies), 4)
        self.assertIn("fake predict /d/000001.png /d/000002.png (284, 0, 658, 370)", r.stderr)


if __name__ == "__main__":
    unittest.main()
