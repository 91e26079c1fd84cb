"""The command line: JSON output, and bad input exits 2 with one line naming the problem."""

import json
import subprocess
import sys

import pytest

from mdrlt.cli import main


def write(tmp_path, name, text):
    p = tmp_path / name
    p.write_text(text)
    return str(p)


BAD = {
    "missing file": (lambda d: str(d / "nope.json"), "nope.json"),
    "unknown format": (lambda d: write(d, "c.txt", "1 2"), "c.txt"),
    "one point": (lambda d: write(d, "one.json", '{"closed": false, "points": [[0, 50]]}'),
                  "one.json"),
    "outside the sheet": (lambda d: write(
        d, "out.json", '{"closed": false, "points": [[50, 100], [150, 0]]}'), "out.json"),
    "self-intersecting": (lambda d: write(
        d, "x.json", '{"closed": true, "points": [[20,20],[80,80],[80,20],[20,80],[20,20]]}'),
        "x.json"),
    "closed does not close": (lambda d: write(
        d, "open.json", '{"closed": true, "points": [[20,20],[80,20],[80,80]]}'), "open.json"),
    "NaN": (lambda d: write(d, "nan.json", '{"closed": false, "points": [[50,100],[NaN,0]]}'),
            "nan.json"),
    "unknown testbed name": (lambda d: "ZZ", "ZZ"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_contour_exits_2_with_one_line(case, tmp_path, capsys):
    make, named = BAD[case]
    code = main(["cut", make(tmp_path), "--trials", "1", "--json"])
    err = capsys.readouterr().err.strip()
    assert code == 2
    assert len(err.splitlines()) == 1 and named in err and "Traceback" not in err


def test_unknown_method_and_bad_trials_exit_2(capsys):
    with pytest.raises(SystemExit) as e:
        main(["cut", "A", "--method", "magic"])
    assert e.value.code == 2 and "magic" in capsys.readouterr().err
    assert main(["cut", "A", "--trials", "0"]) == 2
    assert "--trials" in capsys.readouterr().err


def test_console_script_gives_no_traceback(tmp_path):
    p = subprocess.run([sys.executable, "-m", "mdrlt.cli", "cut", str(tmp_path / "x.npz")],
                       capture_output=True, text=True)
    assert p.returncode == 2 and "Traceback" not in p.stderr and "x.npz" in p.stderr


def test_cut_json_schema(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path))
    assert main(["cut", "H", "--method", "ntb", "--trials", "2", "--seed", "4", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert {"contour", "method", "seed", "trials", "mean_symmetric_difference_mm2",
            "std_symmetric_difference_mm2"} <= set(out)
    assert out["seed"] == 4 and len(out["trials"]) == 2
    assert set(out["trials"][0]) >= {"symmetric_difference_mm2", "lattice_score", "pieces",
                                     "cut_length_mm", "unstable"}


def test_contours_list_and_show(tmp_path, capsys):
    assert main(["contours", "list", "--json"]) == 0
    rows = json.loads(capsys.readouterr().out)
    assert [r["name"] for r in rows] == list("ABCDEFGHIJKLMN")
    png = tmp_path / "a.png"
    assert main(["contours", "show", "A", "--no-order", "--png", str(png), "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert len(info["segments"]) == 2 and len(info["joint_points_mm"]) == 2
    assert png.stat().st_size > 1000


def test_cut_with_arm_tools_reports_tracking_error(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path))
    assert main(["cut", "H", "--trials", "1", "--tools", "arm", "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    err = out["tool_tracking_error_mm"]
    assert set(err) == {"rms", "max"} and 0 <= err["rms"] <= err["max"] < 1.0


def test_render_and_cut_video_write_mp4_and_png(tmp_path, monkeypatch, capsys):
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path))
    mp4 = tmp_path / "h.mp4"
    assert main(["render", "H", "--method", "ntb", "--out", str(mp4), "--size", "160x120",
                 "--json"]) == 0
    info = json.loads(capsys.readouterr().out)
    assert info["frames"] > 10 and mp4.stat().st_size > 1000 and (tmp_path / "h.png").exists()
    assert main(["cut", "H", "--trials", "1", "--video", str(tmp_path / "c.mp4"), "--json"]) == 0
    assert json.loads(capsys.readouterr().out)["video"]["frames"] == info["frames"]
    assert main(["render", "H", "--method", "sdrlt", "--out", str(mp4)]) == 2


def test_regrasp_seconds_are_checked_and_a_setting_of_the_run(tmp_path, capsys):
    """--regrasp-s reaches the Config (the default where not given, none for the arms); a
    reproduction made with an instant regrasp is not resumed with the default one."""
    from dataclasses import replace

    from mdrlt.cli import _config, build_parser
    from mdrlt.config import Config
    from mdrlt.experiments import run_settings
    from mdrlt.rundir import claim
    with pytest.raises(SystemExit) as e:
        main(["cut", "A", "--regrasp-s", "-1"])
    assert e.value.code == 2 and "--regrasp-s" in capsys.readouterr().err
    assert main(["cut", "A", "--tools", "arm", "--regrasp-s", "0.4", "--trials", "1"]) == 2
    assert "kinematic tools" in capsys.readouterr().err  # the arms travel in their own time
    args = build_parser().parse_args(["reproduce", "--regrasp-s", "0", "--out", "x"])
    assert _config(args).cut.regrasp_s == 0.0
    parse = build_parser().parse_args
    assert _config(parse(["reproduce", "--out", "x"])).cut.regrasp_s == Config().cut.regrasp_s
    arm = _config(parse(["cut", "A", "--tools", "arm"]))  # the arms ignore it
    assert arm.sim.tools == "arm" and "regrasp_s" not in arm.to_dict()["cut"]
    library = Config(sim=replace(Config().sim, tools="arm"))  # the same record from the library
    assert library.cut.regrasp_s == 0.0 and library.to_dict() == arm.to_dict()
    out = tmp_path / "repro"
    from mdrlt.contours import load_contour
    instant = replace(Config(), cut=replace(Config().cut, regrasp_s=0.0))  # runs before 0.4
    claim({out / "contours" / "A": run_settings(load_contour("A"), 1, 0, "quick", instant)},
          False)
    code = main(["reproduce", "--contours", "A", "--methods", "ntb", "--trials", "1",
                 "--profile", "quick", "--out", str(out)])
    err = capsys.readouterr().err
    assert code == 2 and "regrasp_s" in err, err


def test_reuse_needs_a_reproduction_folder_other_than_out(tmp_path, capsys):
    from mdrlt.cli import main
    assert main(["reproduce", "--contours", "H", "--reuse", str(tmp_path), "--out",
                 str(tmp_path / "o")]) == 2
    assert "not a `mdrlt reproduce` folder" in capsys.readouterr().err
    assert main(["reproduce", "--contours", "H", "--reuse", str(tmp_path), "--dry-run",
                 "--out", str(tmp_path / "o")]) == 2  # the estimate reads it: refused first
    assert "not a `mdrlt reproduce` folder" in capsys.readouterr().err
    (tmp_path / "o" / "contours").mkdir(parents=True)
    assert main(["reproduce", "--contours", "H", "--reuse", str(tmp_path / "o"), "--out",
                 str(tmp_path / "o")]) == 2
    assert "is the --out folder" in capsys.readouterr().err
