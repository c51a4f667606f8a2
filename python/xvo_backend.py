#!/usr/bin/env python3
"""XVO-family models as a vo-bench external-process backend.

    xvo_backend.py --code DIR --checkpoint FILE [--trust-checkpoint] [--python PATH]
                   [--device cpu|cuda] [--height H --width W] [--crop auto|kitti|none]
                   [--rotation euler|fisher]

DIR is a clone of h2xlab/XVO (the folder that holds the `model` package with
`VOModel` and `params.py`), or ZeroVO code that keeps XVO's interface; FILE the
checkpoint the authors' training saved. methods/xvo.json and methods/zerovo.json
start it; docs/plugins.md says where in the authors' code each convention below
comes from and what is untested.

Before the handshake, in this order, each problem is one line on stderr and
exit status 2: the folders and files exist, the checkpoint is a torch.save
container; a Python with PyTorch runs the
adapter (this one, or the first of --python, /usr/bin/python3 and the python3
executables on PATH that has torch: the adapter re-executes itself with it);
every module the model package imports when it is loaded can be found
(timm, the CUDA correlation extension, mmcv, ...), all named at once; the
model builds; the checkpoint loads (weights only unless --trust-checkpoint)
and fits VOModel.

Conventions:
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

Everything but TorchXVOModel runs without torch, so the set-up checks and the
output-to-pose conversion are tested on machines without PyTorch
(tests/python/test_xvo_backend.py); tests/python/test_xvo_torch.py runs the
whole path through real PyTorch with a stand-in model package.
"""

import argparse
import ast
import importlib.util
import inspect
import math
import os
import shutil
import subprocess
import sys
import zipfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import vo_bench_backend as vb  # noqa: E402

PROG = "xvo_backend"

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

# The folder that holds data/kitti.yaml, the MaskFlownet configuration the
# flow encoder opens (see the comment in that file): the head of XVO reads it
# from par.pretrained_flownet_path, its first release from ./data//kitti.yaml.
CONFIG_DIR = os.path.join(HERE, "xvo_config")
FLOWNET_CONFIG_DIR = os.path.join(CONFIG_DIR, "data")

# The other way to say --trust-checkpoint, without copying a shipped manifest.
TRUST_VARIABLE = "XVO_TRUST_CHECKPOINT"

# Set in the environment of a re-executed adapter, so that it never loops.
REEXEC_VARIABLE = "VO_BENCH_XVO_REEXEC"

VARIABLES = "XVO_CODE (methods/xvo.json) or ZEROVO_CODE (methods/zerovo.json)"
CHECKPOINT_VARIABLES = "XVO_CHECKPOINT or ZEROVO_CHECKPOINT"

# What provides the modules the authors' model package imports at load time,
# for the message that names the missing ones (versions from XVO's README).
REQUIREMENT_HINTS = {
    "torch": "install PyTorch (Debian: python3-torch)",
    "torchvision": "install torchvision (Debian: python3-torchvision)",
    "PIL": "install Pillow (Debian: python3-pil)",
    "yaml": "install PyYAML (Debian: python3-yaml)",
    "numpy": "install NumPy (Debian: python3-numpy)",
    "cv2": "install OpenCV for Python (Debian: python3-opencv; the XVO README pins opencv-python 4.11.0.86)",
    "timm": "install timm (the XVO README pins 1.0.16)",
    "correlation_cuda": "the CUDA correlation extension: build it with 'python setup.py install' in "
                        "model/correlation_package, with CUDA and this same Python",
    "mmcv": "install mmcv-full (the XVO README pins 1.7.2)",
    "pytorch3d": "install pytorch3d (the XVO README installs 0.7.5 for CUDA 11.7)",
    "a_unet": "install a-unet (the XVO README pins 0.0.16)",
}

# What the adapter itself imports to preprocess images (as the authors'
# TestDataset does, with PIL and torchvision transforms).
ADAPTER_MODULES = ("torchvision", "PIL")


class AdapterError(Exception):
    """A problem with the adapter's set-up; the message says what to do."""


# --------------------------------------------------------------------------
# Arguments and path checks (no torch)

def parse_arguments(argv):
    parser = argparse.ArgumentParser(prog=PROG, description="XVO-family models as a vo-bench backend (docs/plugins.md)")
    parser.add_argument("--code", required=True, help="folder of the XVO (or ZeroVO) model code: holds the model/ package")
    parser.add_argument("--checkpoint", required=True, help="checkpoint file saved by the authors' training (.pt/.pth)")
    parser.add_argument("--trust-checkpoint", action="store_true",
                        help="load the checkpoint with full unpickling (weights_only=False): needed for the authors' "
                             "checkpoints, which pickle their StepLR scheduler; runs code from the file, so only for "
                             "files you trust (also: export %s=1)" % TRUST_VARIABLE)
    parser.add_argument("--python", default=None,
                        help="the Python with PyTorch to run in (default: this one, else /usr/bin/python3, else the "
                             "first python3 on PATH that has torch)")
    parser.add_argument("--device", choices=("cpu", "cuda"), default=None,
                        help="torch device (default: cuda when available, else cpu)")
    parser.add_argument("--height", type=int, default=DEFAULT_HEIGHT, help="network input height (default 384)")
    parser.add_argument("--width", type=int, default=DEFAULT_WIDTH, help="network input width (default 640)")
    parser.add_argument("--crop", choices=("auto", "kitti", "none"), default="auto",
                        help="kitti: the authors' 658x370 KITTI crop; auto: that crop for KITTI-size images")
    parser.add_argument("--rotation", choices=("euler", "fisher"), default="euler",
                        help="euler: the pose head's angles (authors' test.py); fisher: SO(3) projection of the "
                             "matrix-Fisher head (authors' test_utils.py)")
    options = parser.parse_args(list(argv))
    if options.height <= 0 or options.width <= 0:
        parser.error("--height and --width must be positive")
    if os.environ.get(TRUST_VARIABLE) == "1":
        options.trust_checkpoint = True
    return options


def _where(path):
    return "" if os.path.isabs(path) else " (relative to %s; give an absolute path)" % os.getcwd()


def check_paths(code, checkpoint):
    """Raises AdapterError naming what is missing and how to provide it."""
    if not os.path.isdir(code):
        what = "does not exist" if not os.path.exists(code) else "is not a folder"
        raise AdapterError(
            "--code %s %s: point %s at a clone of the XVO repository (the folder that holds model/__init__.py)"
            % (code + _where(code), what, VARIABLES))
    if not os.path.isfile(os.path.join(code, "model", "__init__.py")):
        raise AdapterError(
            "--code %s has no model/__init__.py: %s must be the top folder of the XVO (or ZeroVO) code, the one "
            "with the model package" % (code, VARIABLES))
    if not os.path.isfile(checkpoint):
        what = "does not exist" if not os.path.exists(checkpoint) else "is not a file"
        raise AdapterError("--checkpoint %s %s: point %s at the checkpoint file (.pt/.pth)"
                           % (checkpoint + _where(checkpoint), what, CHECKPOINT_VARIABLES))


# --------------------------------------------------------------------------
# The interpreter that has torch (no torch)

_TORCH_PROBE = "import importlib.util, sys; sys.exit(0 if importlib.util.find_spec('torch') else 1)"


def python_has_torch(python):
    """True when `python` runs and can import torch (checked without importing it)."""
    if os.path.realpath(python) == os.path.realpath(sys.executable):
        return importlib.util.find_spec("torch") is not None
    try:
        return subprocess.run([python, "-c", _TORCH_PROBE], stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL, timeout=60).returncode == 0
    except (OSError, subprocess.SubprocessError):
        return False


def interpreter_candidates(explicit=None, path=None):
    """--python alone when given; else this Python, /usr/bin/python3 (Debian's python3-torch), python3 on PATH."""
    if explicit:
        return [explicit]
    found = [sys.executable, "/usr/bin/python3"]
    for folder in (os.environ.get("PATH", "") if path is None else path).split(os.pathsep):
        candidate = os.path.join(folder, "python3") if folder else ""
        if candidate and os.access(candidate, os.X_OK) and not os.path.isdir(candidate):
            found.append(candidate)
    unique, seen = [], set()
    for candidate in found:
        key = os.path.realpath(candidate)
        if key not in seen and os.path.exists(candidate):
            seen.add(key)
            unique.append(candidate)
    return unique


def find_torch_interpreter(candidates):
    """The first candidate that has torch, or None."""
    for candidate in candidates:
        if python_has_torch(candidate):
            return candidate
    return None


def ensure_torch_interpreter(options, argv):
    """Returns when this Python has torch; re-executes the adapter under one that has; else AdapterError."""
    here_ok = importlib.util.find_spec("torch") is not None
    again = os.environ.get(REEXEC_VARIABLE)  # set: this process already is the re-executed adapter
    if options.python:
        if os.path.realpath(options.python) == os.path.realpath(sys.executable):
            if here_ok:
                return
            found = None
        else:
            found = None if again else find_torch_interpreter([options.python])
        if found is None:
            raise AdapterError("--python %s cannot import torch (or does not run); give a Python that has PyTorch "
                               "(Debian: /usr/bin/python3 with python3-torch, python3-torchvision, python3-pil)"
                               % options.python)
    else:
        if here_ok:
            return
        candidates = [c for c in interpreter_candidates() if os.path.realpath(c) != os.path.realpath(sys.executable)]
        found = None if again else find_torch_interpreter(candidates)
        if found is None:
            raise AdapterError("PyTorch is not installed in %s%s; install torch in the Python that runs the adapter "
                               "(Debian: apt install python3-torch python3-torchvision python3-pil) or give --python "
                               "PATH of one that has it (see docs/plugins.md)"
                               % (sys.executable, " nor in " + ", ".join(candidates) if candidates else ""))
        print("%s: PyTorch is not in %s; running under %s, which has it" % (PROG, sys.executable, found),
              file=sys.stderr)
    sys.stderr.flush()
    environment = dict(os.environ)
    environment[REEXEC_VARIABLE] = found
    os.execve(found, [found, os.path.abspath(__file__)] + list(argv), environment)


# --------------------------------------------------------------------------
# What the model package imports when it is loaded (no torch)

def _module_level_imports(path):
    """(level, module, names) of the imports a module runs when it is loaded.

    Only statements directly in the module body: imports inside functions run
    later or never, and imports inside try blocks are optional by intent.
    """
    with open(path, "rb") as f:
        tree = ast.parse(f.read(), filename=path)
    for node in tree.body:
        if isinstance(node, ast.Import):
            for alias in node.names:
                yield 0, alias.name, []
        elif isinstance(node, ast.ImportFrom):
            yield node.level, node.module, [alias.name for alias in node.names]


def _module_file(folder, dotted):
    """folder/a/b.py or folder/a/b/__init__.py for "a.b", or None."""
    base = os.path.join(folder, *dotted.split("."))
    for candidate in (base + ".py", os.path.join(base, "__init__.py")):
        if os.path.isfile(candidate):
            return candidate
    return None


def _is_local(folder, top):
    return os.path.isfile(os.path.join(folder, top + ".py")) or os.path.isdir(os.path.join(folder, top))


def _spec_found(name):
    try:
        return importlib.util.find_spec(name) is not None
    except (ImportError, ValueError):
        return False


def missing_model_requirements(code):
    """[(module, importing file relative to code)] that `import model` (and params) would fail on.

    Follows the package's own imports from model/__init__.py and params.py: a
    relative import resolves inside the package, an absolute one is local when
    the code folder (or the importing file's folder, which XVO's fisher_utils
    adds to sys.path) holds it, and is otherwise looked up without importing.
    """
    code = os.path.abspath(code)
    pending = [os.path.join(code, "model", "__init__.py")]
    if os.path.isfile(os.path.join(code, "params.py")):
        pending.append(os.path.join(code, "params.py"))
    seen, missing = set(), []
    while pending:
        path = pending.pop()
        if path in seen:
            continue
        seen.add(path)
        here = os.path.dirname(path)
        relative = os.path.relpath(path, code)
        for level, module, names in _module_level_imports(path):
            if level > 0:
                base = here
                for _ in range(level - 1):
                    base = os.path.dirname(base)
                if module:
                    target = _module_file(base, module)
                    if target is None:
                        missing.append(("." * level + module, relative))
                    else:
                        pending.append(target)
                        # a.b.c also loads a and a.b
                        parts = module.split(".")
                        for i in range(1, len(parts)):
                            init = _module_file(base, ".".join(parts[:i]))
                            if init:
                                pending.append(init)
                else:  # from . import x: x is a submodule or a name of the package
                    for name in names:
                        target = _module_file(base, name)
                        if target:
                            pending.append(target)
                continue
            top = module.split(".")[0]
            local_root = next((root for root in (code, here) if _is_local(root, top)), None)
            if local_root is not None:
                parts = module.split(".")
                for i in range(1, len(parts) + 1):
                    target = _module_file(local_root, ".".join(parts[:i]))
                    if target:
                        pending.append(target)
                continue
            if not _spec_found(top) and top not in [m for m, _ in missing]:
                missing.append((top, relative))
    return missing


def check_requirements(code):
    """AdapterError naming every module the model package or the adapter needs and this Python lacks."""
    missing = missing_model_requirements(code)
    for module in ADAPTER_MODULES:
        if not _spec_found(module) and module not in [m for m, _ in missing]:
            missing.append((module, "python/xvo_backend.py (image preprocessing)"))
    if not missing:
        return
    # The names first: vo-bench shows the first 300 characters of this line.
    parts = []
    for module, importer in missing:
        if module.startswith("."):
            parts.append("%s from %s: not in the code folder, is the clone complete?" % (module, importer))
        else:
            parts.append("%s from %s: %s" % (module, importer, REQUIREMENT_HINTS.get(module, "install it")))
    raise AdapterError("%s cannot import %s, which the model code needs (in %s: %s)"
                       % (sys.executable, ", ".join(m for m, _ in missing), code, "; ".join(parts)))


# --------------------------------------------------------------------------
# Checks on the model's interface and the checkpoint file (no torch)

def check_forward_signature(model_class):
    """AdapterError when VOModel.forward needs more than the 6-channel image pair."""
    try:
        signature = inspect.signature(model_class.forward)
    except (TypeError, ValueError):
        return
    required = [p.name for p in list(signature.parameters.values())[1:]
                if p.default is inspect.Parameter.empty and p.kind in (p.POSITIONAL_ONLY, p.POSITIONAL_OR_KEYWORD)]
    if len(required) > 1:
        raise AdapterError(
            "VOModel.forward(%s) takes more than the image pair: this looks like ZeroVO's multi-input model "
            "(intrinsics map, metric depth, language features, as the commented-out test() in XVO's test_utils.py "
            "calls it); this adapter feeds XVO's interface, forward(x) with the 6-channel pair, only"
            % ", ".join(required))


def checkpoint_container(path):
    """"zip" (torch.save since 1.6), "pickle" (older torch.save) or None for anything else."""
    if zipfile.is_zipfile(path):
        return "zip"
    with open(path, "rb") as f:
        return "pickle" if f.read(1) == b"\x80" else None


def check_checkpoint_container(checkpoint):
    if checkpoint_container(checkpoint) is None:
        raise AdapterError("--checkpoint %s is not a PyTorch checkpoint (neither the zip archive torch.save writes nor "
                           "an older pickle)" % checkpoint)


def _code_location(error, code):
    """"model/flownet.py:33" for the innermost frame of `error` inside the code folder, or ""."""
    location = ""
    if not code:
        return location
    traceback = error.__traceback__
    while traceback is not None:
        filename = traceback.tb_frame.f_code.co_filename
        if os.path.abspath(filename).startswith(code + os.sep):
            location = "%s:%d" % (os.path.relpath(filename, code), traceback.tb_lineno)
        traceback = traceback.tb_next
    return location


def describe(error, code):
    location = _code_location(error, code)
    text = "%s: %s" % (type(error).__name__, str(error).strip().splitlines()[0] if str(error).strip() else "")
    return text + (" (at %s)" % location if location else "")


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
# The torch-dependent part: model building, checkpoint loading, preprocessing, inference

def load_checkpoint_state(torch, checkpoint, trust):
    """The checkpoint's state_dict ('model_state_dict' of the authors' dict, or a bare one)."""
    check_checkpoint_container(checkpoint)
    weights_only = "weights_only" in inspect.signature(torch.load).parameters
    if not weights_only and not trust:
        raise AdapterError("torch %s cannot load weights only (its torch.load has no weights_only); if you trust "
                           "--checkpoint %s, export %s=1 (or add --trust-checkpoint to the manifest's command)"
                           % (torch.__version__, checkpoint, TRUST_VARIABLE))
    try:
        if weights_only:
            state = torch.load(checkpoint, map_location="cpu", weights_only=not trust)
        else:
            state = torch.load(checkpoint, map_location="cpu")
    except Exception as error:
        if weights_only and not trust and type(error).__name__ == "UnpicklingError":
            raise AdapterError(
                "--checkpoint %s holds pickled Python objects besides tensors (the authors' main.py saves its optimizer "
                "and StepLR scheduler in the file), which torch.load refuses with weights_only=True; if you trust the "
                "file, export %s=1 (or add --trust-checkpoint to the manifest's command)" % (checkpoint, TRUST_VARIABLE))
        raise AdapterError("--checkpoint %s could not be read by torch.load: %s" % (checkpoint, describe(error, "")))
    if isinstance(state, dict) and "model_state_dict" in state:
        state = state["model_state_dict"]
    if not isinstance(state, dict) or not all(torch.is_tensor(v) for v in state.values()):
        raise AdapterError("--checkpoint %s holds no state_dict (expected a dict of tensors, or the authors' dict with "
                           "'model_state_dict')" % checkpoint)
    return {(k[len("module."):] if k.startswith("module.") else k): v for k, v in state.items()}


class TorchXVOModel:
    """Builds VOModel from the code folder, loads the checkpoint; predicts one pair at a time."""

    def __init__(self, options, torch):
        self.torch = torch
        self.options = options
        if options.device == "cuda" and not torch.cuda.is_available():
            raise AdapterError("--device cuda: torch %s in %s sees no CUDA device" % (torch.__version__, sys.executable))
        self.device = torch.device(options.device or ("cuda" if torch.cuda.is_available() else "cpu"))
        if self.device.type == "cpu":
            print("%s: running on the CPU; XVO's flow encoder calls a correlation extension written for CUDA "
                  "(model/correlation_package), so expect it to fail on CPU tensors" % PROG, file=sys.stderr)
        if (options.height, options.width) != (DEFAULT_HEIGHT, DEFAULT_WIDTH):
            print("%s: input %dx%d differs from the released model's %dx%d; the checkpoint may not fit"
                  % (PROG, options.width, options.height, DEFAULT_WIDTH, DEFAULT_HEIGHT), file=sys.stderr)
        code = os.path.abspath(options.code)
        self.net = self.build(code)
        state = load_checkpoint_state(torch, os.path.abspath(options.checkpoint), options.trust_checkpoint)
        try:
            result = self.net.load_state_dict(state, strict=False)
        except RuntimeError as error:  # a weight of another shape
            raise AdapterError("--checkpoint %s does not fit VOModel: %s" % (options.checkpoint, describe(error, code)))
        if result.missing_keys:
            raise AdapterError("--checkpoint %s does not fit VOModel: %d weights missing, e.g. %s"
                               % (options.checkpoint, len(result.missing_keys), ", ".join(result.missing_keys[:3])))
        if result.unexpected_keys:  # auxiliary heads of a multi-modal checkpoint; the pose needs none of them
            print("%s: ignoring %d checkpoint weights the pose model does not use, e.g. %s"
                  % (PROG, len(result.unexpected_keys), result.unexpected_keys[0]), file=sys.stderr)
        self.net.to(self.device).eval()
        self.cache = (None, None)
        self.grey_noted = False

    def build(self, code):
        sys.path.insert(0, code)
        # The first release opens ./data//kitti.yaml: build from the code folder
        # when the clone has that file, else from the adapter's copy.
        build_dir = code if os.path.isfile(os.path.join(code, "data", "kitti.yaml")) else CONFIG_DIR
        cwd = os.getcwd()
        os.chdir(build_dir)
        try:
            if os.path.isfile(os.path.join(code, "params.py")):
                try:
                    import params  # the authors' configuration module
                except Exception as error:
                    raise AdapterError("importing params.py from --code %s failed: %s" % (code, describe(error, code)))
                par = getattr(params, "par", None)
                if par is not None:
                    par.multi_modal = False  # pose heads only, as the README's test instructions set it
                    configured = getattr(par, "pretrained_flownet_path", None)
                    if configured is not None and not os.path.isfile(os.path.join(str(configured), "kitti.yaml")):
                        # The head of XVO names a folder on the authors' machine here.
                        print("%s: params.par.pretrained_flownet_path %s has no kitti.yaml; using %s"
                              % (PROG, configured, FLOWNET_CONFIG_DIR), file=sys.stderr)
                        par.pretrained_flownet_path = FLOWNET_CONFIG_DIR
            try:
                import model as xvo_model
            except ImportError as error:
                name = getattr(error, "name", None)
                hint = REQUIREMENT_HINTS.get(name or "", "")
                raise AdapterError("importing the model package from --code %s failed: %s%s"
                                   % (code, describe(error, code), "; needs " + hint if hint else ""))
            except Exception as error:
                raise AdapterError("importing the model package from --code %s failed: %s" % (code, describe(error, code)))
            if not hasattr(xvo_model, "VOModel"):
                raise AdapterError("--code %s: the model package has no VOModel; is this the XVO repository?" % code)
            check_forward_signature(xvo_model.VOModel)
            try:
                return xvo_model.VOModel()
            except Exception as error:
                raise AdapterError("building VOModel() from --code %s failed: %s" % (code, describe(error, code)))
        finally:
            os.chdir(cwd)

    def preprocess(self, image_path, box):
        from PIL import Image
        from torchvision.transforms import functional as tf
        from torchvision.transforms import InterpolationMode
        image = Image.open(image_path)
        if image.mode != "RGB":
            if not self.grey_noted:
                print("%s: %s is a %s image, not RGB: converted to RGB (a grey channel is repeated); XVO was trained "
                      "on colour (KITTI image_2)" % (PROG, image_path, image.mode), file=sys.stderr)
                self.grey_noted = True
            image = image.convert("RGB")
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
        if not isinstance(outputs, (tuple, list)):
            outputs = (outputs,)
        pose = outputs[0] if outputs else None
        if not torch.is_tensor(pose) or pose.numel() != 6:
            raise ValueError("VOModel returned a pose output of shape %s; expected 6 numbers (tx, ty, tz, rx, ry, rz) "
                             "for one image pair" % (shape_of(torch, pose),))
        fisher = outputs[1] if len(outputs) > 1 else None
        if fisher is not None and (not torch.is_tensor(fisher) or fisher.numel() != 9):
            raise ValueError("VOModel returned a rotation output of shape %s; expected the 9 matrix-Fisher numbers"
                             % (shape_of(torch, fisher),))
        return (pose.detach().cpu().reshape(-1).tolist(),
                fisher.detach().cpu().reshape(-1).tolist() if fisher is not None else None)


def shape_of(torch, value):
    return str(tuple(value.shape)) if torch.is_tensor(value) else type(value).__name__


def load_model(options):
    """The only torch-dependent step of the set-up."""
    try:
        import torch
    except ImportError as error:
        raise AdapterError("PyTorch cannot be imported in %s: %s" % (sys.executable, error))
    return TorchXVOModel(options, torch)


# --------------------------------------------------------------------------
# The backend

class XVOBackend(vb.Backend):
    name = "xvo"
    translation = "metric"

    def __init__(self, *argv):
        self.options = parse_arguments(argv)
        try:
            check_paths(self.options.code, self.options.checkpoint)
            self.model = self.load_model(self.options)
        except AdapterError as error:
            fail(error)
        except Exception as error:  # anything else the model code raises while loading: still one line
            fail("loading the model failed: %s" % describe(error, os.path.abspath(self.options.code)))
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


def fail(error):
    # One line: vo-bench appends the child's last stderr line to its error.
    print("%s: %s" % (PROG, error), file=sys.stderr)
    sys.exit(2)


def main(argv):
    options = parse_arguments(argv)
    try:
        check_paths(options.code, options.checkpoint)
        check_checkpoint_container(options.checkpoint)  # before the slow imports
        ensure_torch_interpreter(options, argv)
        check_requirements(options.code)
    except AdapterError as error:
        fail(error)
    vb.run(XVOBackend, argv)


if __name__ == "__main__":
    main(sys.argv[1:])
