"""Make any Python VO method a vo-bench external-process backend.

vo-bench starts the method as a child process and speaks line-delimited JSON
over its stdin/stdout (protocol 1, docs/plugins.md). This module does the
protocol; a method implements three methods:

    import vo_bench_backend as vb

    class MyModel(vb.Backend):
        name = "my_model"
        translation = "metric"            # or "up-to-scale"

        def begin(self, info):            # info: id, width, height, rate_hz, camera (dict or None)
            self.previous = None

        def step(self, image_path, t_ns):  # -> 3x4 T_(i-1,i), or None for the first frame
            image = load(image_path)
            pose = None if self.previous is None else self.model(self.previous, image)
            self.previous = image
            return pose                   # list of lists, numpy array or torch tensor (3x4 or 4x4)

    if __name__ == "__main__":
        vb.run(MyModel)

`self.frame_index` holds the index of the frame being stepped. Whatever the
method prints goes to stderr (the run log): the protocol keeps the real
stdout to itself. An exception in step() becomes an error reply for that
sequence; the process keeps serving the next one.
"""

import json
import math
import os
import sys
import traceback

PROTOCOL = 1


class Backend:
    name = "python"
    translation = "metric"

    def begin(self, info):
        pass

    def step(self, image_path, t_ns):
        raise NotImplementedError

    def end(self):
        pass


def _flatten_pose(pose):
    if hasattr(pose, "detach"):  # torch tensor
        pose = pose.detach().cpu()
    if hasattr(pose, "tolist"):  # numpy array or tensor
        pose = pose.tolist()
    rows = [list(row) for row in pose]
    if len(rows) == 4:
        rows = rows[:3]
    if len(rows) != 3 or any(len(row) != 4 for row in rows):
        raise ValueError("step() must return a 3x4 or 4x4 pose, got %r" % (pose,))
    flat = [float(value) for row in rows for value in row]
    # JSON has no NaN: a non-finite entry travels as null and vo-bench reports an invalid pose.
    return [value if math.isfinite(value) else None for value in flat]


def run(backend_class, argv=None):
    """Serves vo-bench on stdin/stdout until it says bye or closes stdin."""
    # Keep the protocol channel private: fd 1 becomes stderr for everyone
    # else (print, C extensions, CUDA warnings), the protocol writes to a dup.
    protocol_out = os.fdopen(os.dup(1), "w", buffering=1)
    os.dup2(2, 1)
    sys.stdout = sys.stderr
    backend = backend_class(*(argv or []))

    def send(message):
        protocol_out.write(json.dumps(message, allow_nan=False) + "\n")
        protocol_out.flush()

    first = True
    failed = False
    for line in sys.stdin:
        if not line.strip():
            continue
        message = json.loads(line)
        kind = message.get("type")
        if kind == "hello":
            if message.get("protocol") != PROTOCOL:
                print("vo_bench_backend: host speaks protocol %r, this helper %d" % (message.get("protocol"), PROTOCOL),
                      file=sys.stderr)
            send({"type": "hello", "protocol": PROTOCOL, "name": backend.name, "translation": backend.translation})
        elif kind == "sequence_begin":
            first, failed = True, False
            try:
                backend.begin(message)
            except Exception as error:  # reported with the first frame
                traceback.print_exc()
                failed = "begin() failed: %s: %s" % (type(error).__name__, error)
        elif kind == "frame":
            index = message["index"]
            if failed:
                send({"type": "error", "message": failed})
                continue
            backend.frame_index = index
            try:
                pose = backend.step(message["image_path"], message["t_ns"])
                if first:
                    send({"type": "pose", "index": index, "T": None})
                elif pose is None:
                    raise ValueError("step() returned None for frame %d, which is not the first" % index)
                else:
                    send({"type": "pose", "index": index, "T": _flatten_pose(pose)})
            except Exception as error:
                traceback.print_exc()
                failed = "frame %d: %s: %s" % (index, type(error).__name__, error)
                send({"type": "error", "message": failed})
            first = False
        elif kind == "sequence_end":
            try:
                backend.end()
            except Exception:
                traceback.print_exc()
        elif kind == "bye":
            break
        else:
            print("vo_bench_backend: ignoring message type %r" % kind, file=sys.stderr)
    protocol_out.close()
