"""python/vo_bench_backend.py keeps working without the extension: the worked example
(example_oracle_backend.py) speaks protocol 1 under an isolated interpreter that cannot import
vobench (no PYTHONPATH, the source folder's vobench package has no compiled _core)."""

import json
import pathlib
import subprocess
import sys

ROOT = pathlib.Path(__file__).resolve().parents[3]


def test_example_backend_without_vobench(tmp_path):
    poses = tmp_path / "poses.txt"
    # Frame 1 one metre ahead of frame 0 along z, frame 2 another metre.
    poses.write_text("1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 1\n1 0 0 0 0 1 0 0 0 0 1 2\n")
    messages = [
        {"type": "hello", "protocol": 1, "host": "vo-bench"},
        {"type": "sequence_begin", "id": "s", "width": 8, "height": 8, "rate_hz": 10, "camera": None},
        {"type": "frame", "index": 0, "t_ns": 0, "image_path": "/nonexistent/0.png"},
        {"type": "frame", "index": 1, "t_ns": 100000000, "image_path": "/nonexistent/1.png"},
        {"type": "frame", "index": 2, "t_ns": 200000000, "image_path": "/nonexistent/2.png"},
        {"type": "sequence_end"},
        {"type": "bye"},
    ]
    # The source folder's package explains itself instead of half-importing.
    check = subprocess.run([sys.executable, "-I", "-c", "import sys; sys.path.insert(0, %r); import vobench"
                            % str(ROOT / "python")], capture_output=True, text=True)
    assert check.returncode != 0 and "compiled module vobench._core" in check.stderr
    result = subprocess.run([sys.executable, "-I", str(ROOT / "python/example_oracle_backend.py"), str(poses)],
                            input="".join(json.dumps(m) + "\n" for m in messages), capture_output=True, text=True,
                            timeout=60, env={"PATH": "/usr/bin:/bin"})
    assert result.returncode == 0, result.stderr
    replies = [json.loads(line) for line in result.stdout.splitlines() if line.strip()]
    assert replies[0]["type"] == "hello" and replies[0]["protocol"] == 1
    assert [r["type"] for r in replies[1:]] == ["pose", "pose", "pose"]
    assert replies[1]["T"] is None
    assert replies[2]["T"] == [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1]
    assert replies[3]["T"] == [1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 1]
