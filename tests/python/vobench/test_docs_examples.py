"""Runs every example of docs/python.md, so the page stays true to the code.

The ```python blocks run in order in one interpreter (they build on each other, as cells of a
notebook do), in a fresh folder, with vo-bench on PATH and VO_BENCH_FIXTURES set. A ```text block
right after a python block is that block's expected output, compared exactly; ```text followed by
more words (e.g. "```text one run") is shown but not compared (numbers that vary by machine). A
block whose first line is "# needs torch" is skipped with a message when torch is missing."""

import contextlib
import io
import os
import re

import pytest

from conftest import FIXTURES, ROOT, VO_BENCH

DOC = ROOT / "docs" / "python.md"
FENCE = re.compile(r"^```([^\n]*)\n(.*?)^```\s*$", re.S | re.M)


def blocks():
    """(code, expected output or None) for every python block, in page order."""
    found = [(m.group(1).strip(), m.group(2)) for m in FENCE.finditer(DOC.read_text(encoding="utf-8"))]
    out = []
    for k, (info, body) in enumerate(found):
        if info != "python":
            continue
        expected = None
        if k + 1 < len(found) and found[k + 1][0] == "text":
            expected = found[k + 1][1]
        out.append((body, expected))
    return out


def torch_available():
    try:
        import torch  # noqa: F401
        return True
    except ImportError:
        return False


def test_every_example_runs(tmp_path, monkeypatch):
    if not FIXTURES.is_dir():
        pytest.skip("%s is absent: the examples read it" % FIXTURES)
    examples = blocks()
    assert len(examples) >= 8, "docs/python.md lost its examples"
    monkeypatch.chdir(tmp_path)
    monkeypatch.setenv("VO_BENCH_FIXTURES", str(FIXTURES))
    monkeypatch.setenv("PATH", os.path.dirname(VO_BENCH) + os.pathsep + os.environ["PATH"])
    namespace = {"__name__": "__docs__"}
    skipped = []
    for number, (code, expected) in enumerate(examples, 1):
        if code.startswith("# needs torch") and not torch_available():
            skipped.append(number)
            continue
        printed = io.StringIO()
        with contextlib.redirect_stdout(printed):
            exec(compile(code, "docs/python.md example %d" % number, "exec"), namespace)
        if expected is not None:
            assert printed.getvalue() == expected, "example %d printed:\n%s" % (number, printed.getvalue())
    if skipped:
        print("docs/python.md examples %s need torch, which is not installed: not run" % skipped)
