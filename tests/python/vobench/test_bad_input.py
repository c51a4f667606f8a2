"""Bad input crosses into Python as exceptions, never as a crash: wrong shapes, NaN,
non-contiguous and wrong-dtype arrays, bad stamps, bad files. File errors carry the command
line's exact message (vobench.InputError, a ValueError, with file and line); array errors the
same wording with "NAME pose I" in place of "FILE:LINE"."""

import numpy as np
import pytest

import vobench
from conftest import cli_error


def drive(n=300, seed=3):
    truth = vobench.synthetic.random_drive(n, seed)
    return truth, vobench.synthetic.noisy_estimate(truth, seed + 1)


def scores(result):
    sequence = result["sequences"][0]
    return [sequence[k] for k in ("t_err", "r_err", "ate", "s_err", "s_err_printed")]


@pytest.mark.parametrize("shape", [(300, 3, 3), (300, 13), (300,), (3, 4), (300, 4, 3), (300, 2, 3, 4)])
def test_wrong_shapes(shape):
    _, est = drive()
    with pytest.raises(vobench.InputError, match=r"est: found an array of shape .*; expected poses of shape "
                                                 r"Nx3x4, Nx4x4 or Nx12"):
        vobench.evaluate(est, np.zeros(shape), est_name="est")


def test_homogeneous_last_row_and_too_few_poses():
    truth, est = drive()
    bad = est.matrices()
    bad[7, 3, 0] = 0.5
    with pytest.raises(vobench.InputError, match=r"est pose 7: found last row 0.5 0 0 1; expected 0 0 0 1"):
        vobench.evaluate(truth, bad)
    with pytest.raises(vobench.InputError, match=r"a sequence needs at least 2"):
        vobench.evaluate(truth.poses[:1], est.poses[:1])
    with pytest.raises(vobench.InputError, match=r"est: 299 poses, gt has 300; expected one pose per GT pose"):
        vobench.evaluate(truth, est.poses[1:])


@pytest.mark.parametrize("value", [np.nan, np.inf, -np.inf])
@pytest.mark.parametrize("where", [(0, 0, 3), (150, 1, 1), (299, 2, 3)])
def test_non_finite_values(value, where):
    truth, est = drive()
    poses = np.array(est.poses)
    poses[where] = value
    with pytest.raises(vobench.InputError) as error:
        vobench.evaluate(truth, poses)
    assert str(error.value) == ("est pose %d: found a value that is not finite (nan or inf); expected finite "
                                "numbers" % where[0])
    with pytest.raises(vobench.InputError):
        vobench.Trajectory(poses)


def test_non_contiguous_and_other_layouts_give_the_same_numbers():
    truth, est = drive()
    expected = scores(vobench.evaluate(truth, est))
    wide = np.zeros((2 * len(est), 3, 8))
    wide[::2, :, ::2] = est.poses  # every other pose and column of a bigger array
    strided = wide[::2, :, ::2]
    assert not strided.flags.c_contiguous
    assert scores(vobench.evaluate(truth, strided)) == expected
    fortran = np.asfortranarray(est.matrices())
    assert scores(vobench.evaluate(truth.poses, fortran)) == expected
    reversed_twice = np.array(est.poses)[::-1][::-1]
    assert scores(vobench.evaluate(truth, reversed_twice)) == expected
    assert scores(vobench.evaluate(truth, est.poses.tolist())) == expected  # nested lists


def test_dtypes():
    truth, est = drive()
    as_float32 = np.asarray(est.poses, dtype=np.float32)
    # float32 is accepted and widened: the numbers are those of the widened values.
    assert scores(vobench.evaluate(truth, as_float32)) == scores(vobench.evaluate(truth, as_float32.astype(float)))
    identity = np.tile(np.hstack([np.eye(3, dtype=np.int32), np.zeros((3, 1), np.int32)]), (300, 1, 1))
    identity[:, 2, 3] = np.arange(300)  # integers: a straight drive
    assert vobench.evaluate(identity, identity)["sequences"][0]["ate"] == 0.0
    for bad in (est.poses.astype(np.complex128), est.poses.astype(object), np.full((300, 12), "1.0"),
                est.poses.astype(bool)):
        with pytest.raises(vobench.InputError, match=r"est: found dtype .*; expected real numbers"):
            vobench.evaluate(truth, bad)
    for not_poses in ({"poses": 1}, None, 3.0):
        with pytest.raises(TypeError, match="est: expected an array-like of numbers"):
            vobench.evaluate(truth, not_poses)


def test_rotation_messages_match_the_file_reader(tmp_path):
    truth, est = drive()
    poses = np.array(est.poses)
    poses[3, :, :3] *= 1.2  # not orthonormal
    vobench.write_trajectory(tmp_path / "gt.txt", truth)
    lines = [" ".join("%.17g" % v for v in p.ravel()) for p in poses]
    (tmp_path / "est.txt").write_text("\n".join(lines) + "\n")
    file_message = cli_error("eval", tmp_path / "gt.txt", tmp_path / "est.txt")
    location, _, what = file_message.partition(": ")
    assert location == "%s:4" % (tmp_path / "est.txt")
    with pytest.raises(vobench.InputError) as error:
        vobench.evaluate(truth, poses)
    assert str(error.value) == "est pose 3: " + what
    poses[3, :, :3] = -np.array(est.poses)[3, :, :3]  # a reflection: determinant -1
    with pytest.raises(vobench.InputError, match=r"est pose 3: found a rotation with determinant -1"):
        vobench.evaluate(truth, poses)


def test_stamps():
    truth, est = drive()
    ns = np.arange(300, dtype=np.int64) * 100_000_000
    with pytest.raises(vobench.InputError, match=r"gt stamps_ns: found an array of shape \(299,\); expected \(300,\)"):
        vobench.evaluate(truth, est, gt_stamps_ns=ns[1:], est_stamps_ns=ns)
    with pytest.raises(vobench.InputError, match=r"expected integers"):
        vobench.evaluate(truth, est, gt_stamps_ns=ns.astype(float), est_stamps_ns=ns)
    backwards = ns.copy()
    backwards[10] = backwards[9]
    with pytest.raises(vobench.InputError, match=r"est pose 10: found a duplicate timestamp 900000000 ns after "
                                                 r"900000000 ns; expected strictly increasing timestamps"):
        vobench.evaluate(truth, est, gt_stamps_ns=ns, est_stamps_ns=backwards)
    seconds = ns * 1e-9
    seconds[5] = np.nan
    with pytest.raises(vobench.InputError, match=r"est stamps\[5\]: found nan"):
        vobench.evaluate(truth, est, gt_stamps=ns * 1e-9, est_stamps=seconds)
    with pytest.raises(vobench.InputError, match=r"in seconds and in nanoseconds"):
        vobench.evaluate(truth, est, est_stamps=ns * 1e-9, est_stamps_ns=ns)
    with pytest.raises(vobench.InputError, match=r"has timestamps but gt has none"):
        vobench.evaluate(truth, est, est_stamps_ns=ns)
    with pytest.raises(vobench.InputError, match=r"0 of 300 stamps match gt"):
        vobench.evaluate(truth, est, gt_stamps_ns=ns, est_stamps_ns=ns + 50_000_000)
    # The same stamps in seconds and in ns pair the same way.
    a = vobench.evaluate(truth, est, gt_stamps=ns * 1e-9, est_stamps=ns * 1e-9 + 0.002)
    b = vobench.evaluate(truth, est, gt_stamps_ns=ns, est_stamps_ns=ns + 2_000_000)
    assert a["sequences"][0]["pairing"]["method"] == "timestamps" and scores(a) == scores(b)


def test_bad_files_carry_the_cli_message_file_and_line(tmp_path, fixtures):
    gt = fixtures / "kitti/poses/00.txt"
    cases = {
        "columns.txt": "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1\n",
        "token.txt": "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 0 0 1 0 0 0 0 1 x\n",
        "nan.txt": "1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0 nan 0 1 0 0 0 0 1 0\n",
        "empty.txt": "",
        "quaternion.tum": "0.0 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0 1.5\n",
        "backwards.tum": "0.2 0 0 0 0 0 0 1\n0.1 0 0 0 0 0 0 1\n",
    }
    for name, text in cases.items():
        path = tmp_path / name
        path.write_text(text)
        expected = cli_error("eval", gt, path)
        with pytest.raises(vobench.InputError) as error:
            vobench.evaluate(gt, path)
        assert str(error.value) == expected
        assert isinstance(error.value, ValueError)
        with pytest.raises(vobench.InputError) as read_error:
            vobench.read_trajectory(path)
        assert read_error.value.file == str(path)
        if name != "empty.txt":
            assert read_error.value.line == 2 and str(read_error.value).startswith("%s:2: " % path)
    missing = tmp_path / "missing.txt"
    with pytest.raises(vobench.InputError) as error:
        vobench.evaluate(gt, missing)
    assert str(error.value) == cli_error("eval", gt, missing)
    # Values that cannot be used: the command line's message (a usage error there, exit 2), as
    # vobench.OptionError with the option, the value and the keyword that took it.
    for option, value, keyword in (("--protocol", "devkit", "protocol"), ("--align", "sim2", "align"),
                                   ("--gt-format", "csv", "gt_format"), ("--rpe-unit", "km", "rpe_unit"),
                                   ("--rpe-pairs", "every", "rpe_pairs"), ("--est-axes", "nde", "est_axes"),
                                   ("--yaw-axis", "w", "yaw_axis"), ("--rpe-delta", "-1", "rpe_delta"),
                                   ("--max-time-diff", "-0.5", "max_time_diff"), ("--align-frames", "0", "align_frames")):
        cli = cli_error("eval", gt, gt, option, value, status=2)
        typed = float(value) if keyword in ("rpe_delta", "max_time_diff") else value
        typed = int(value) if keyword == "align_frames" else typed
        with pytest.raises(vobench.OptionError) as error:
            vobench.evaluate(gt, gt, **{keyword: typed})
        assert str(error.value) == cli
        assert (error.value.option, error.value.keyword) == (option, keyword)
        assert isinstance(error.value, vobench.InputError) and isinstance(error.value, ValueError)
    with pytest.raises(vobench.OptionError, match=r"--align sim4: unknown alignment; .*did you mean 'sim3'"):
        vobench.evaluate(gt, gt, align="sim4")
    # Options that depend on each other, and an RPE delta no pair reaches.
    with pytest.raises(vobench.OptionError, match=r"--max-interpolation-gap 0.5: applies only with --interpolate-gt"):
        vobench.evaluate(gt, gt, max_interpolation_gap=0.5)
    with pytest.raises(vobench.OptionError, match=r"--t-start/--t-end .*: the range is empty"):
        vobench.evaluate(gt, gt, t_start=10, t_end=5)
    assert str(pytest.raises(vobench.OptionError, vobench.evaluate, gt, gt, rpe_delta=1e6, rpe_unit="m").value) == \
        cli_error("eval", gt, gt, "--rpe-delta", "1e6", "--rpe-unit", "m", status=2)
    # An alignment the poses given cannot determine names the file, as on the command line.
    with pytest.raises(vobench.OptionError) as error:
        vobench.evaluate(gt, gt, align="sim3", align_frames=1)
    assert str(error.value) == cli_error("eval", gt, gt, "--align", "sim3", "--align-frames", "1", status=2)


def test_mistyped_keywords_and_wrong_types(fixtures):
    gt = fixtures / "kitti/poses/00.txt"
    with pytest.raises(TypeError, match=r"evaluate\(\) got an unexpected keyword argument 'aling'; did you mean "
                                        r"'align'"):
        vobench.evaluate(gt, gt, aling="sim3")
    with pytest.raises(TypeError, match=r"'rpe_unit'"):
        vobench.evaluate(gt, gt, rpe_units="m")
    with pytest.raises(TypeError, match=r"rpe_delta: expected a number, found <class 'str'>"):
        vobench.evaluate(gt, gt, rpe_delta="10")
    with pytest.raises(TypeError, match=r"align_frames: expected a number of poses"):
        vobench.evaluate(gt, gt, align_frames=2.5)
    with pytest.raises(TypeError, match=r"align: expected a name"):
        vobench.evaluate(gt, gt, align=3)
    with pytest.raises(TypeError, match=r"interpolate_gt: expected True or False"):
        vobench.evaluate(gt, gt, interpolate_gt="yes")


def test_datasets_and_images(tmp_path):
    (tmp_path / "empty").mkdir()
    with pytest.raises(vobench.InputError) as error:
        vobench.open(tmp_path / "empty")
    assert str(error.value) == cli_error("datasets", "info", tmp_path / "empty")
    # A path that is not there is bad input; a mistyped loader name a usage error with a suggestion.
    with pytest.raises(vobench.InputError, match="not a directory and not a dataset name") as error:
        vobench.open(tmp_path / "nowhere")
    assert not isinstance(error.value, vobench.OptionError)
    with pytest.raises(vobench.OptionError, match=r"path_or_name kiti: not a directory and not a dataset name "
                                                  r"\(.*\); did you mean 'kitti'"):
        vobench.open("kiti")
    with pytest.raises(vobench.OptionError, match=r"--kind kitty: unknown dataset kind; .*did you mean 'kitti'") as error:
        vobench.open(tmp_path / "empty", kind="kitty")
    assert error.value.keyword == "kind"


def test_the_interpreter_is_still_fine():
    truth, est = drive()
    assert vobench.evaluate(truth, est)["sequences"][0]["frames"] == 300
