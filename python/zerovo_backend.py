#!/usr/bin/env python3
"""ZeroVO / XVO as a vo-bench external-process backend.

    zerovo_backend.py --code DIR --checkpoint FILE [--device cpu|cuda]
                      [--height H --width W] [--crop auto|kitti|none]
                      [--rotation euler|fisher]

DIR is a clone of the authors' model code (the folder that holds the `model`
package with `VOModel`), FILE the checkpoint saved by their training script.
The adapter needs PyTorch (and what the model code imports: torchvision, timm,
PyYAML, Pillow, the compiled correlation extension) in the Python that runs it.

Conventions (docs/plugins.md, "ZeroVO / XVO adapter", says where in the
authors' code each one comes from):
  * input: the (previous, current) RGB pair, KITTI-size images cropped to the
    658x370 window starting at column 284, both resized (bicubic) to 384x640,
    scaled to [0, 1] without mean/std normalisation, stacked as 6 channels;
    no intrinsics go in.
  * output: a 6-vector (tx, ty, tz, rx, ry, rz), metres and degrees, with
    R = Rz(rz) Ry(ry) Rx(rx); and 9 numbers of a matrix-Fisher parameter whose
    projection onto SO(3) is an alternative rotation estimate.
  * frame: the training labels are P_(i-1)^-1 P_i of KITTI camera poses, i.e.
    T_(i-1,i) in the camera's own axes (x right, y down, z forward): what
    vo-bench wants, so no axis change is applied.

Everything but load_model() and the TorchXVOModel class runs without torch, so
the argument checks and the output-to-pose conversion are tested here
(tests/python/test_zerovo_backend.py) on machines without PyTorch.
"""

import argparse
import math
import os
import sys

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
import vo_bench_backend as vb  # noqa: E402

PROG = "zerovo_backend"

# The transformer of the released model is built for 96x160 feature maps,
# i.e. 384x640 input images; other sizes do not fit the checkpoint.
DEFAULT_HEIGHT = 384
DEFAULT_WIDTH = 640

# The fixed KITTI crop of the authors' test loader: rows 0..369, columns
# 284..941 (the middle of the 184..384 range their training crop samples from).
KITTI_CROP_LEFT = 284
KITTI_CROP_TOP = 0
KITTI_CROP_WIDTH = 658
KITTI_CROP_HEIGHT = 370


class AdapterError(Exception):
    """A problem with the adapter's set-up; the message says what to do."""


# --------------------------------------------------------------------------
# Arguments and set-up checks (no torch)

def parse_arguments(argv):
    parser = argparse.ArgumentParser(prog=PROG, description="ZeroVO/XVO as a vo-bench backend (docs/plugins.md)")
    parser.add_argument("--code", required=True, help="folder of the ZeroVO/XVO model code (holds the model/ package)")
    parser.add_argument("--checkpoint", required=True, help="checkpoint file saved by the authors' training (.pt/.pth)")
    parser.add_argument("--device", choices=("cpu", "cuda"), default=None,
                        help="torch device (default: cuda when available, else cpu)")
    parser.add_argument("--height", type=int, default=DEFAULT_HEIGHT, help="network input height (default 384)")
    parser.add_argument("--width", type=int, default=DEFAULT_WIDTH, help="network input width (default 640)")
    parser.add_argument("--crop", choices=("auto", "kitti", "none"), default="auto",
                        help="kitti: the authors' 658x370 KITTI crop; auto: that crop for KITTI-size images")
    parser.add_argument("--rotation", choices=("euler", "fisher"), default="euler",
                        help="euler: the pose head's angles (authors' test script); fisher: SO(3) projection of the "
                             "matrix-Fisher head (authors' validation code)")
    options = parser.parse_args(list(argv))
    if options.height <= 0 or options.width <= 0:
        parser.error("--height and --width must be positive")
    return options


def _where(path):
    return "" if os.path.isabs(path) else " (relative to %s; give an absolute path)" % os.getcwd()


def check_paths(code, checkpoint):
    """Raises AdapterError naming what is missing and how to provide it."""
    if not os.path.isdir(code):
        what = "does not exist" if not os.path.exists(code) else "is not a folder"
        raise AdapterError(
            "--code %s %s: point ZEROVO_CODE at a clone of the ZeroVO/XVO repository "
            "(the folder that holds model/__init__.py)" % (code + _where(code), what))
    if not os.path.isfile(os.path.join(code, "model", "__init__.py")):
        raise AdapterError(
            "--code %s has no model/__init__.py: ZEROVO_CODE must be the top folder of the ZeroVO/XVO "
            "repository, the one with the model package" % code)
    if not os.path.isfile(checkpoint):
        what = "does not exist" if not os.path.exists(checkpoint) else "is not a file"
        raise AdapterError(
            "--checkpoint %s %s: point ZEROVO_CHECKPOINT at the ZeroVO/XVO checkpoint file (.pt/.pth)"
            % (checkpoint + _where(checkpoint), what))


def import_torch():
    try:
        import torch  # noqa: F401
    except ImportError as error:
        raise AdapterError(
            "PyTorch is not installed in %s; install torch in the environment that runs the adapter "
            "(see docs/plugins.md) [%s]" % (sys.executable, error))
    return torch


# --------------------------------------------------------------------------
# Output-to-pose conversion (no torch)

def rot_x(a):
    c, s = math.cos(a), math.sin(a)
    return [[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]]


def rot_y(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]]


def rot_z(a):
    c, s = math.cos(a), math.sin(a)
    return [[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]]


def matmul3(a, b):
    return [[sum(a[r][k] * b[k][c] for k in range(3)) for c in range(3)] for r in range(3)]


def euler_degrees_to_rotation(rx, ry, rz):
    """R = Rz(rz) Ry(ry) Rx(rx), angles in degrees about the camera's x, y, z axes."""
    rad = math.pi / 180.0
    return matmul3(rot_z(rz * rad), matmul3(rot_y(ry * rad), rot_x(rx * rad)))


def _largest_eigenvector_sym4(n):
    """Eigenvector of the largest eigenvalue of a symmetric 4x4 matrix (cyclic Jacobi)."""
    a = [list(map(float, row)) for row in n]
    v = [[1.0 if r == c else 0.0 for c in range(4)] for r in range(4)]
    for _ in range(100):
        off = sum(a[p][q] ** 2 for p in range(4) for q in range(4) if p != q)
        if off < 1e-30:
            break
        for p in range(3):
            for q in range(p + 1, 4):
                if abs(a[p][q]) < 1e-300:
                    continue
                theta = (a[q][q] - a[p][p]) / (2.0 * a[p][q])
                t = math.copysign(1.0, theta) / (abs(theta) + math.sqrt(theta * theta + 1.0))
                c = 1.0 / math.sqrt(t * t + 1.0)
                s = t * c
                for k in range(4):  # A <- A J
                    akp, akq = a[k][p], a[k][q]
                    a[k][p], a[k][q] = c * akp - s * akq, s * akp + c * akq
                for k in range(4):  # A <- J^T A
                    apk, aqk = a[p][k], a[q][k]
                    a[p][k], a[q][k] = c * apk - s * aqk, s * apk + c * aqk
                for k in range(4):  # V <- V J
                    vkp, vkq = v[k][p], v[k][q]
                    v[k][p], v[k][q] = c * vkp - s * vkq, s * vkp + c * vkq
    best = max(range(4), key=lambda i: a[i][i])
    return [v[k][best] for k in range(4)]


def quaternion_to_rotation(w, x, y, z):
    norm = math.sqrt(w * w + x * x + y * y + z * z)
    w, x, y, z = w / norm, x / norm, y / norm, z / norm
    return [[1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)]]


def nearest_rotation(m):
    """The rotation R maximising trace(R^T M) for a 3x3 M (9 numbers row-major or 3 rows).

    This is the special-orthogonal Procrustes solution U diag(1, 1, det(U V^T)) V^T
    of M = U S V^T, the mode of a matrix-Fisher distribution with parameter M,
    computed here through the quaternion form (trace(R^T M) = q^T K q) so that it
    needs no linear-algebra library.
    """
    if len(m) == 9:
        m = [list(m[0:3]), list(m[3:6]), list(m[6:9])]
    (a, b, c), (d, e, f), (g, h, i) = [[float(x) for x in row] for row in m]
    k = [[a + e + i, h - f, c - g, d - b],
         [h - f, a - e - i, b + d, c + g],
         [c - g, b + d, e - a - i, f + h],
         [d - b, c + g, f + h, i - a - e]]
    return quaternion_to_rotation(*_largest_eigenvector_sym4(k))


def xvo_output_to_pose(pose6, fisher9=None, rotation="euler"):
    """The model's outputs for one pair -> row-major 3x4 T_(i-1,i) as three rows.

    pose6: (tx, ty, tz, rx, ry, rz), metres and degrees; fisher9: the 9 numbers
    of the rotation head, used when rotation == "fisher". No axis change: the
    model's frame already is the camera's (x right, y down, z forward).
    """
    values = [float(x) for x in pose6]
    if len(values) != 6:
        raise ValueError("expected 6 pose outputs (tx, ty, tz, rx, ry, rz), got %d" % len(values))
    if rotation == "fisher":
        if fisher9 is None or len(fisher9) != 9:
            raise ValueError("--rotation fisher needs the model's 9 rotation outputs")
        r = nearest_rotation(fisher9)
    elif rotation == "euler":
        r = euler_degrees_to_rotation(values[3], values[4], values[5])
    else:
        raise ValueError("rotation must be euler or fisher, got %r" % (rotation,))
    t = values[:3]
    return [r[row] + [t[row]] for row in range(3)]


def crop_box(width, height, mode):
    """(left, top, crop_width, crop_height) for the authors' KITTI crop, or None."""
    if mode == "none":
        return None
    kitti_like = 1220 <= width <= 1245 and 365 <= height <= 380
    if mode == "auto" and not kitti_like:
        return None
    if width < KITTI_CROP_LEFT + KITTI_CROP_WIDTH or height < KITTI_CROP_TOP + KITTI_CROP_HEIGHT:
        raise ValueError("--crop kitti needs images of at least %dx%d, got %dx%d"
                         % (KITTI_CROP_LEFT + KITTI_CROP_WIDTH, KITTI_CROP_TOP + KITTI_CROP_HEIGHT, width, height))
    return (KITTI_CROP_LEFT, KITTI_CROP_TOP, KITTI_CROP_WIDTH, KITTI_CROP_HEIGHT)


# --------------------------------------------------------------------------
# The torch-dependent part: model loading, preprocessing, inference

class TorchXVOModel:
    """Loads VOModel from the code folder and the checkpoint; predicts one pair at a time."""

    def __init__(self, options, torch):
        self.torch = torch
        self.options = options
        if options.device == "cuda" and not torch.cuda.is_available():
            raise AdapterError("--device cuda: torch %s in %s sees no CUDA device" % (torch.__version__, sys.executable))
        self.device = torch.device(options.device or ("cuda" if torch.cuda.is_available() else "cpu"))
        if self.device.type == "cpu":
            print("%s: running on the CPU; the XVO flow encoder's correlation layer is a CUDA extension "
                  "(model/correlation_package) and may refuse CPU tensors" % PROG, file=sys.stderr)
        if (options.height, options.width) != (DEFAULT_HEIGHT, DEFAULT_WIDTH):
            print("%s: input %dx%d differs from the released model's %dx%d; the checkpoint may not fit"
                  % (PROG, options.width, options.height, DEFAULT_WIDTH, DEFAULT_HEIGHT), file=sys.stderr)
        code = os.path.abspath(options.code)
        checkpoint = os.path.abspath(options.checkpoint)
        sys.path.insert(0, code)
        # The model code opens its configuration by relative paths (data/*.yaml):
        # build it from its own folder, then come back.
        cwd = os.getcwd()
        os.chdir(code)
        try:
            try:
                import params  # the authors' configuration module, when the code has one
                if hasattr(params, "par"):
                    params.par.multi_modal = False  # pose heads only, as in their test instructions
            except ImportError:
                pass
            try:
                import model as xvo_model
            except Exception as error:
                raise AdapterError("importing the model package from --code %s failed: %s: %s (install what the "
                                   "ZeroVO/XVO README lists in %s)" % (code, type(error).__name__, error, sys.executable))
            if not hasattr(xvo_model, "VOModel"):
                raise AdapterError("--code %s: the model package has no VOModel; is this the ZeroVO/XVO repository?" % code)
            self.net = xvo_model.VOModel()
        finally:
            os.chdir(cwd)
        try:
            state = torch.load(checkpoint, map_location="cpu")
        except Exception as error:
            raise AdapterError("--checkpoint %s could not be read by torch.load: %s: %s"
                               % (checkpoint, type(error).__name__, error))
        if isinstance(state, dict) and "model_state_dict" in state:
            state = state["model_state_dict"]
        if not isinstance(state, dict):
            raise AdapterError("--checkpoint %s holds no state_dict (expected a dict with 'model_state_dict')" % checkpoint)
        state = {(k[len("module."):] if k.startswith("module.") else k): v for k, v in state.items()}
        result = self.net.load_state_dict(state, strict=False)
        if result.missing_keys:
            raise AdapterError("--checkpoint %s does not fit VOModel: %d weights missing, e.g. %s"
                               % (checkpoint, len(result.missing_keys), ", ".join(result.missing_keys[:3])))
        if result.unexpected_keys:  # auxiliary heads of a multi-modal checkpoint; the pose needs none of them
            print("%s: ignoring %d checkpoint weights the pose model does not use, e.g. %s"
                  % (PROG, len(result.unexpected_keys), result.unexpected_keys[0]), file=sys.stderr)
        self.net.to(self.device).eval()
        self.cache = (None, None)

    def preprocess(self, image_path, box):
        from PIL import Image
        from torchvision.transforms import functional as tf
        from torchvision.transforms import InterpolationMode
        image = Image.open(image_path).convert("RGB")
        if box is not None:
            left, top, width, height = box
            image = tf.crop(image, top, left, height, width)
        image = tf.resize(image, [self.options.height, self.options.width], interpolation=InterpolationMode.BICUBIC)
        return tf.to_tensor(image)  # 3xHxW in [0, 1], no normalisation

    def image(self, image_path, box):
        if self.cache[0] != image_path:
            self.cache = (image_path, self.preprocess(image_path, box))
        return self.cache[1]

    def predict(self, previous_path, current_path, box):
        torch = self.torch
        previous = self.image(previous_path, box)
        current = self.image(current_path, box)
        pair = torch.cat((previous, current), 0).unsqueeze(0).to(self.device)
        with torch.no_grad():
            outputs = self.net(pair)
        pose = outputs[0][0].detach().cpu().tolist()
        fisher = outputs[1][0].detach().cpu().reshape(-1).tolist() if len(outputs) > 1 and outputs[1] is not None else None
        return pose, fisher


def load_model(options):
    """The only torch-dependent step of the set-up."""
    return TorchXVOModel(options, import_torch())


# --------------------------------------------------------------------------
# The backend

class ZeroVOBackend(vb.Backend):
    name = "zerovo"
    translation = "metric"

    def __init__(self, *argv):
        self.options = parse_arguments(argv)
        try:
            check_paths(self.options.code, self.options.checkpoint)
            self.model = self.load_model(self.options)
        except AdapterError as error:
            # One line: vo-bench appends the child's last stderr line to its error.
            print("%s: %s" % (PROG, error), file=sys.stderr)
            sys.exit(2)
        self.previous = None
        self.box = None

    def load_model(self, options):
        return load_model(options)

    def begin(self, info):
        self.previous = None
        self.box = crop_box(int(info["width"]), int(info["height"]), self.options.crop)

    def step(self, image_path, t_ns):
        previous, self.previous = self.previous, image_path
        if previous is None:
            return None
        pose6, fisher9 = self.model.predict(previous, image_path, self.box)
        return xvo_output_to_pose(pose6, fisher9, self.options.rotation)


if __name__ == "__main__":
    vb.run(ZeroVOBackend, sys.argv[1:])
