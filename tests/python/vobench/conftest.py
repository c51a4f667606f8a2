"""Shared set-up of the vobench tests (pytest, under the Python the module was built for).

CTest passes PYTHONPATH (build/python), VO_BENCH_EXECUTABLE (build/cli/vo-bench) and
VO_BENCH_FIXTURES (../shared/fixtures). Run by hand from the repository root:
    PYTHONPATH=build/python /usr/bin/python3 -m pytest -q tests/python/vobench
"""

import json
import math
import os
import pathlib
import re
import subprocess
import sys

import pytest

ROOT = pathlib.Path(__file__).resolve().parents[3]
if not os.environ.get("PYTHONPATH"):
    sys.path.insert(0, str(ROOT / "build" / "python"))

VO_BENCH = os.environ.get("VO_BENCH_EXECUTABLE", str(ROOT / "build" / "cli" / "vo-bench"))
FIXTURES = pathlib.Path(os.environ.get("VO_BENCH_FIXTURES", str(ROOT.parent / "shared" / "fixtures")))


def run_cli(*args, check=True, env=None):
    """Runs vo-bench; returns the CompletedProcess (text). check: exit 0 expected."""
    result = subprocess.run([VO_BENCH] + [str(a) for a in args], capture_output=True, text=True, env=env)
    if check and result.returncode != 0:
        raise AssertionError("vo-bench %s exited %d:\n%s%s" % (" ".join(map(str, args)), result.returncode,
                                                              result.stdout, result.stderr))
    return result


def cli_json(*args, env=None):
    return json.loads(run_cli(*args, env=env).stdout)


def cli_error(*args, status=1):
    """The one-line message vo-bench prints for an input error (exit 1) or a usage error (exit 2:
    an option value it cannot use), without its prefix."""
    result = run_cli(*args, check=False)
    assert result.returncode == status, (result.returncode, result.stdout, result.stderr)
    line = result.stderr.strip().splitlines()[-1]
    match = re.match(r"vo-bench [\w-]+: error: (.*)$", line)
    assert match, line
    return match.group(1)


@pytest.fixture
def fixtures():
    if not FIXTURES.is_dir():
        pytest.skip("%s is absent: skipping the real-data check" % FIXTURES)
    return FIXTURES


def largest_difference(expected, actual, path="$"):
    """The largest relative difference max(|a-b| / max(1, |a|)) between two JSON-like values,
    failing on any difference of structure, keys, types or strings."""
    if isinstance(expected, dict):
        assert isinstance(actual, dict), path
        assert sorted(expected) == sorted(actual), (path, sorted(expected), sorted(actual))
        return max([largest_difference(expected[k], actual[k], path + "." + k) for k in expected] or [0.0])
    if isinstance(expected, list):
        assert isinstance(actual, list) and len(expected) == len(actual), (path, expected, actual)
        return max([largest_difference(e, a, "%s[%d]" % (path, i))
                    for i, (e, a) in enumerate(zip(expected, actual))] or [0.0])
    if isinstance(expected, bool) or expected is None or isinstance(expected, str):
        assert expected == actual, (path, expected, actual)
        return 0.0
    assert isinstance(actual, (int, float)) and not isinstance(actual, bool), (path, expected, actual)
    if math.isnan(expected) or math.isnan(actual):
        assert math.isnan(expected) and math.isnan(actual), (path, expected, actual)
        return 0.0
    return abs(expected - actual) / max(1.0, abs(expected))
