"""Ordinary mistakes exit 2 with one line, run directories refuse other settings (changing
nothing there), damaged files are redone, and Ctrl-C of training exits 130 with one line."""

import json
import os
import signal
import subprocess
import sys
import time

import pytest

from mdrlt.cli import _xy, main
from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.experiments import profile_settings
from mdrlt.errors import MdrltError
from mdrlt.rundir import claim, contour_settings
from mdrlt.train import readable

TRAIN = ["train", "H", "--pinch", "60", "50", "--iterations", "1", "--batch", "20",
         "--workers", "1", "--json"]


@pytest.fixture(autouse=True)
def _cache(tmp_path, monkeypatch):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    monkeypatch.chdir(tmp_path)


def run(argv, capsys) -> tuple[int, str]:
    """main's exit code (argparse's too) and its stderr."""
    capsys.readouterr()
    try:
        code = main(argv)
    except SystemExit as e:
        code = e.code
    return code, capsys.readouterr().err.strip()


def assert_one_line(code, err, *named):
    assert code == 2, err
    assert len(err.splitlines()) == 1 and "Traceback" not in err, err
    for n in named:
        assert n in err, err


def snapshot(folder) -> dict:
    return {str(p): p.read_bytes() for p in sorted(folder.rglob("*")) if p.is_file()}


def bad_search_run(d):
    d.mkdir()
    (d / "selection.json").write_text('{"variant": "sdrlt", "contour": "H"}')
    (d / "manifest.json").write_text('{"order": [0, 1], "reversed": false, "fixed_pins": []}')
    return str(d)


def damaged_config(d):
    d.mkdir()
    (d / "config.json").write_text("{not json")
    return str(d)


def a_file(d):
    d.write_text("x")
    return str(d)


CASES = {  # argv (given a fresh path), what the line names
    "negative seed": (lambda p: ["cut", "H", "--seed", "-5"], "--seed"),
    "huge seed": (lambda p: ["cut", "H", "--seed", str(2**40)], "--seed"),
    "no candidates": (lambda p: ["cut", "H", "--method", "sfp", "--candidates", "0"],
                      "--candidates"),
    "negative candidates": (lambda p: ["cut", "H", "--method", "sfp", "--candidates", "-3"],
                            "--candidates"),
    "absurd trials": (lambda p: ["cut", "H", "--trials", "1000000000"], "--trials"),
    "trials not a number": (lambda p: ["cut", "H", "--trials", "abc"], "--trials"),
    "negative step size": (lambda p: TRAIN + ["--step-size", "-1", "--out", str(p)],
                           "--step-size"),
    "gamma above 1": (lambda p: TRAIN + ["--gamma", "2", "--out", str(p)], "--gamma"),
    "a fork bomb": (lambda p: ["search", "H", "--workers", "100000", "--out", str(p)],
                    "--workers"),
    "negative segment": (lambda p: TRAIN + ["--segment", "-1", "--out", str(p)], "--segment"),
    "negative fps": (lambda p: ["render", "H", "--out", f"{p}.mp4", "--fps", "-1"], "--fps"),
    "zero fps": (lambda p: ["render", "H", "--out", f"{p}.mp4", "--fps", "0"], "--fps"),
    "NaN fps": (lambda p: ["render", "H", "--out", f"{p}.mp4", "--fps", "nan"], "--fps"),
    "huge size": (lambda p: ["render", "H", "--out", f"{p}.mp4", "--size", "99999x480"],
                  "--size"),
    "render out a folder": (lambda p: ["render", "H", "--out", str(p.parent)], "folder"),
    "video in a missing folder": (lambda p: ["cut", "H", "--video", f"{p}/x/c.mp4"],
                                  "no such folder"),
    "png in a missing folder": (lambda p: ["contours", "show", "H", "--no-order", "--png",
                                           f"{p}/x/a.png"], "no such folder"),
    "png a folder": (lambda p: ["contours", "show", "H", "--no-order", "--png",
                                str(p.parent)], "folder"),
    "run a file": (lambda p: ["cut", "H", "--method", "sdrlt", "--run", a_file(p)], "--run"),
    "run missing": (lambda p: ["cut", "H", "--method", "mdrlt2", "--run", str(p)], "--run"),
    "selection missing keys": (lambda p: ["cut", "H", "--method", "sdrlt", "--run",
                                          bad_search_run(p)], "pinch_points"),
    "train out a file": (lambda p: TRAIN + ["--out", a_file(p)], "is a file"),
    "search out a file": (lambda p: ["search", "H", "--out", a_file(p)], "is a file"),
    "reproduce out a file": (lambda p: ["reproduce", "--contours", "H", "--out", a_file(p)],
                             "is a file"),
    "reproduce out under a file": (lambda p: ["reproduce", "--contours", "H", "--out",
                                              f"{a_file(p)}/r"], "is a file"),
    "damaged training config": (lambda p: TRAIN + ["--out", damaged_config(p)], "config.json"),
}


@pytest.mark.parametrize("case", sorted(CASES))
def test_mistake_exits_2_with_one_line(case, tmp_path, capsys):
    make, named = CASES[case]
    assert_one_line(*run(make(tmp_path / "x"), capsys), named)


@pytest.mark.skipif(os.geteuid() == 0, reason="root writes in read-only folders")
def test_read_only_out_exits_2(tmp_path, capsys):
    ro = tmp_path / "ro"
    ro.mkdir(mode=0o500)
    assert_one_line(*run(["reproduce", "--contours", "H", "--out", str(ro / "r")], capsys),
                    "cannot write")


def test_points_and_show_are_readable(tmp_path, capsys):
    assert _xy([58.333333333333336, 50.0]) == "(58.333, 50)"
    assert main(["contours", "show", "A", "--no-order", "--png", str(tmp_path / "pic")]) == 0
    out = capsys.readouterr().out
    assert "wrote " + str(tmp_path / "pic.png") in out and (tmp_path / "pic.png").is_file()
    assert not any(c in out for c in "[]{}'"), out  # no Python reprs


def test_train_refuses_other_settings_and_redoes_damaged_files(tmp_path, capsys):
    out = tmp_path / "t"
    assert main(TRAIN[:-1] + ["--out", str(out)]) == 0  # not --json: the cost comes first
    assert capsys.readouterr().out.startswith("H TRPO: at most 1 TRPO policy trained (20 ")
    before = snapshot(out)
    code, err = run(TRAIN + ["--seed", "3", "--out", str(out)], capsys)
    assert_one_line(code, err, "train.seed (0 there, 3 now)", "--overwrite")
    assert snapshot(out) == before
    # a damaged policy is rebuilt, never reported as done
    (out / "policy.zip").write_bytes(b"garbage")
    assert run(TRAIN + ["--out", str(out)], capsys)[0] == 0 and readable(out / "policy.zip")
    # a damaged last checkpoint too: retrained from the start
    (out / "checkpoints" / "iter_0001.zip").write_bytes(b"PK")
    (out / "policy.zip").unlink()
    capsys.readouterr()
    assert main(TRAIN + ["--out", str(out)]) == 0
    assert json.loads(capsys.readouterr().out)["resumed_from_iteration"] == 0
    assert readable(out / "checkpoints" / "iter_0001.zip")
    # --overwrite starts over with the new settings
    assert run(TRAIN + ["--seed", "3", "--overwrite", "--out", str(out)], capsys)[0] == 0
    assert json.loads((out / "config.json").read_text())["train"]["seed"] == 3


def test_a_folder_of_other_files_is_never_emptied(tmp_path, capsys):
    (tmp_path / "mine").mkdir()
    (tmp_path / "mine" / "notes.txt").write_text("keep")
    code, err = run(TRAIN + ["--overwrite", "--out", str(tmp_path / "mine")], capsys)
    assert_one_line(code, err, "no config.json")
    assert (tmp_path / "mine" / "notes.txt").read_text() == "keep"


def test_a_refused_training_leaves_no_run_directory(tmp_path, capsys):
    code, err = run(TRAIN + ["--workers", "3", "--out", str(tmp_path / "t")], capsys)
    assert_one_line(code, err, "multiple")
    assert not (tmp_path / "t").exists()  # so the corrected command is no "other settings"


def test_search_refuses_other_settings(tmp_path, capsys):
    out = tmp_path / "s"
    claim({out: contour_settings(load_contour("H"), variant="mdrlt2", seed=0,
                                 profile=profile_settings("quick"),
                                 config=Config().to_dict())})
    before = snapshot(out)
    code, err = run(["search", "H", "--profile", "quick", "--seed", "1", "--out", str(out)], capsys)
    assert_one_line(code, err, "seed (0 there, 1 now)")
    assert snapshot(out) == before


def test_a_run_of_another_mujoco_is_refused_and_other_versions_resume(tmp_path, capsys):
    """Another MuJoCo moves every episode's result: a folder recorded under one is neither
    resumed (search, reproduce) nor reused; a new commit or torch resumes, and so does a
    record made before versions were recorded."""
    import mujoco

    from mdrlt.experiments import reusable, reuse_kind
    from mdrlt.rundir import check_reproduction
    out = tmp_path / "s"
    settings = contour_settings(load_contour("H"), variant="mdrlt2", seed=0,
                                profile=profile_settings("quick"), config=Config().to_dict())
    claim({out: settings})
    record = json.loads((out / "settings.json").read_text())
    assert record["versions"]["mujoco"] == mujoco.__version__

    def recorded(**versions):
        (out / "settings.json").write_text(json.dumps(
            {**record, "versions": {**record["versions"], **versions}}))

    recorded(git_commit="0" * 40, torch="0.0", cpu="another")
    claim({out: settings})  # resumes
    recorded(mujoco="3.0.0")
    before = snapshot(out)
    code, err = run(["search", "H", "--profile", "quick", "--seed", "0", "--out", str(out)],
                    capsys)
    assert_one_line(code, err, f'versions.mujoco ("3.0.0" there, "{mujoco.__version__}" now)')
    assert snapshot(out) == before
    repro = tmp_path / "r"
    (repro / "contours").mkdir(parents=True)
    out.rename(repro / "contours" / "H")
    with pytest.raises(MdrltError, match="versions.mujoco"):
        check_reproduction(repro, settings)
    old, mine = record, json.loads(json.dumps({**record, "versions": {
        **record["versions"], "mujoco": "3.0.0"}}))
    assert reusable("ntb", old, old) and not reusable("ntb", old, mine)
    # what `reproduce --reuse` (and its --dry-run estimate, from unrecorded settings) takes
    (repro / "contours" / "H" / "ntb.json").write_text(json.dumps({"trials": [1.0]}))
    assert reuse_kind("H", "ntb", settings, [repro]) is None  # recorded under "3.0.0"
    (repro / "contours" / "H" / "settings.json").write_text(json.dumps(record))
    assert reuse_kind("H", "ntb", settings, [repro]) == "result"
    unversioned = {k: v for k, v in record.items() if k != "versions"}
    assert reusable("ntb", unversioned, mine)
    (repro / "contours" / "H" / "settings.json").write_text(json.dumps(unversioned))
    claim({repro / "contours" / "H": settings})  # made before versions were recorded


def test_a_search_manifest_of_another_mujoco_is_refused(tmp_path, monkeypatch):
    """The search's own manifest (a second line behind its run directory) names what differs;
    a manifest of another commit is resumed."""
    from mdrlt.search import multipoint
    planned = {"order": [0], "reversed": False, "fixed_pins": [], "candidates": [[[50, 50]]]}
    monkeypatch.setattr(multipoint, "plan_search", lambda *a: dict(planned))
    out = tmp_path / "s"
    out.mkdir()
    now = multipoint.versions()
    manifest = out / "manifest.json"
    manifest.write_text(json.dumps({**planned, "versions": {**now, "mujoco": "3.0.0"}}))
    with pytest.raises(MdrltError, match=r'versions.mujoco \("3.0.0" there'):
        multipoint.run_search(load_contour("H"), "mdrlt1", out, "quick", quiet=True)

    class Resumed(Exception):
        pass

    def resumed(*a, **k):
        raise Resumed
    monkeypatch.setattr(multipoint.SearchProfile, "train_config", resumed)
    manifest.write_text(json.dumps({**planned, "versions": {**now, "git_commit": "0" * 40}}))
    with pytest.raises(Resumed):  # past the check, on to training
        multipoint.run_search(load_contour("H"), "mdrlt1", out, "quick", quiet=True)


def test_reproduce_refuses_other_settings_and_redoes_damaged_results(tmp_path, capsys):
    args = ["reproduce", "--contours", "H", "--methods", "ntb", "--trials", "1", "--json",
            "--out", "r"]
    assert run(args, capsys)[0] == 0
    before = snapshot(tmp_path / "r")
    code, err = run(args + ["--trials", "2", "--seed", "3"], capsys)
    assert_one_line(code, err, "trials (1 there, 2 now)", "seed (0 there, 3 now)")
    assert snapshot(tmp_path / "r") == before
    result = tmp_path / "r" / "contours" / "H" / "ntb.json"
    result.write_text("{")
    assert run(args, capsys)[0] == 0
    assert json.loads(result.read_text())["trials"]


def test_ctrl_c_of_train_exits_130_with_one_line(tmp_path):
    out = tmp_path / "t"
    p = subprocess.Popen([sys.executable, "-m", "mdrlt.cli", *TRAIN[:-3], "--iterations", "200",
                          "--workers", "2", "--batch", "40", "--out", str(out)],
                         stderr=subprocess.PIPE, text=True, start_new_session=True,
                         # a runner started in the background ignores SIGINT, and its
                         # children inherit that: give the CLI the default Ctrl-C
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    t0 = time.time()
    while not (out / "checkpoints" / "iter_0001.zip").exists() and time.time() - t0 < 120:
        time.sleep(0.1)
    os.killpg(p.pid, signal.SIGINT)
    err = p.communicate(timeout=60)[1]
    assert p.returncode == 130 and "Traceback" not in err
    assert err.strip().splitlines()[-1] == "mdrlt: interrupted"
    assert readable(out / "checkpoints" / "iter_0001.zip")


BASE = {"cut": ["cut", "H"], "render": ["render", "H", "--out", "v.mp4"],
        "train": ["train", "H", "--pinch", "60", "50", "--out", "t"],
        "search": ["search", "H", "--out", "s"],
        "reproduce": ["reproduce", "--contours", "H", "--out", "r"]}
BAD_NUMBERS = ["-1", "0", "-0.5", "nan", "inf", "1e12", "3x", ""]


def test_every_bad_number_of_every_command_exits_2_at_once(tmp_path, capsys):
    """Generated: each numeric option of each command with values out of its range."""
    from mdrlt.cli import RANGES, build_parser
    commands = next(a for a in build_parser()._actions if a.dest == "command").choices
    cases = 0
    t0 = time.time()
    for name, argv in BASE.items():
        for action in commands[name]._actions:
            if action.type not in (int, float) or action.nargs is not None:
                continue
            for bad in BAD_NUMBERS:
                try:
                    v = action.type(bad)
                except ValueError:
                    v = None  # argparse refuses it
                ok, _ = RANGES.get(action.dest, (lambda v: 0 < v <= 240, None))  # else: fps
                if v is not None and ok(v):
                    continue
                assert_one_line(*run(argv + [action.option_strings[0], bad], capsys),
                                action.option_strings[0])
                cases += 1
    assert cases > 60 and time.time() - t0 < 30
    assert not any(tmp_path.iterdir())  # nothing written
