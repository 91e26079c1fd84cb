"""scripts/regrasp_check.py: which selections it cuts again, and the table it reports."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import regrasp_check as rc  # noqa: E402

#: mean mm² per method; on "arc" (no joints) MDRLT-2 repeats MDRLT-1
SHAPES = {"loop": dict(ntb=100, sfp=60, stp=70, sdrlt=50, mdrlt1=40, mdrlt2=30),
          "arc": dict(ntb=200, sfp=100, stp=120, sdrlt=100, mdrlt1=80, mdrlt2=80)}


@pytest.fixture
def run(tmp_path):
    for name, methods in SHAPES.items():
        d = tmp_path / "contours" / name
        d.mkdir(parents=True)
        (d / "settings.json").write_text(json.dumps(dict(contour=name, closed=name == "loop")))
        for m, mean in methods.items():
            res = dict(mean_symmetric_difference_mm2=mean, std_symmetric_difference_mm2=1.0)
            if name == "arc" and m == "mdrlt2":
                res["same_as"] = "mdrlt1"
            (d / f"{m}.json").write_text(json.dumps(res))
    return tmp_path


def test_only_searches_of_their_own_are_cut_again_and_rows_resume(run, monkeypatch, tmp_path):
    cut = []

    def fake(job):  # as `cut_again` does, without the physics
        folder, settings, method, v, out = job
        cut.append((settings["contour"], method, v))
        row = dict(shape=f"{settings['contour']}:{method}", contour=settings["contour"],
                   method=method, mean_symmetric_difference_mm2=90.0 if method == "mdrlt2"
                   else 44.0, std_symmetric_difference_mm2=2.0)
        rc.JsonLines(out, dict(regrasp_s=v)).add(row)
        return row

    monkeypatch.setattr(rc, "run_jobs", lambda fn, jobs, **kw: [fake(j) for j in jobs])
    results = rc.load([run])
    rows = rc.measure(results, [0.5], tmp_path / "rows.jsonl", workers=1)
    assert sorted(cut) == [("arc", "mdrlt1", 0.5), ("loop", "mdrlt1", 0.5), ("loop", "mdrlt2", 0.5)]
    cut.clear()
    assert rc.measure(results, [0.5], tmp_path / "rows.jsonl", workers=1) == rows and not cut
    lines = rc.report(results, rc.variants(results, rows))
    table = {line.split(" | ")[0].lstrip("| "): line for line in lines if line.startswith("| ")}
    # recorded: MDRLT-1 (.6 + .6) / 2, SDRLT (.5 + .5) / 2, MDRLT-2 (.7 + .6) / 2, best on both
    assert table["0 (recorded)"] == "| 0 (recorded) | +0.450 | +0.500 | +0.600 | +0.650 | " \
        "+0.100 | 2 of 2 |"
    # at 0.5 s: MDRLT-1 44 on both (.56, .78), MDRLT-2 90 on loop and MDRLT-1's 44 on arc
    assert table["0.5 cut again"] == "| 0.5 cut again | +0.450 | +0.500 | +0.670 | +0.440 | +0.170 | 1 of 2 |"
    assert table["loop"] == "| loop | yes | 50.0 | 40.0 | 44.0 | 30.0 | 90.0 |"


def test_zero_seconds_is_refused(run, monkeypatch, capsys):
    monkeypatch.setattr(sys, "argv", ["regrasp_check.py", str(run), "--regrasp", "0"])
    with pytest.raises(SystemExit) as e:
        rc.cli(rc.main)
    assert e.value.code == 2 and "--regrasp" in capsys.readouterr().err


def test_a_searched_folder_adds_its_column(run, tmp_path):
    searched = tmp_path / "searched"
    for name, mdrlt in (("loop", (60, 35)), ("arc", (90, 90))):
        d = searched / "contours" / name
        d.mkdir(parents=True)
        (d / "settings.json").write_text(json.dumps(dict(config=dict(cut=dict(regrasp_s=0.4)))))
        for m, mean in zip(("ntb", "mdrlt1", "mdrlt2"), (SHAPES[name]["ntb"], *mdrlt)):
            (d / f"{m}.json").write_text(json.dumps(dict(mean_symmetric_difference_mm2=mean)))
    got = rc.load_searched(searched)
    assert got["regrasp_s"] == 0.4 and sorted(got["results"]) == ["arc", "loop"]
    results = rc.load([run])
    columns = rc.variants(results, {}, got)
    assert list(columns) == ["0 (recorded)", "0.4 searched"]
    table = {line.split(" | ")[0].lstrip("| "): line for line in rc.report(results, columns)
             if line.startswith("| ")}
    # MDRLT-1 (.4 + .55) / 2, MDRLT-2 (.65 + .55) / 2; best on both (arc: tied with MDRLT-1)
    assert table["0.4 searched"] == "| 0.4 searched | +0.450 | +0.500 | +0.475 | +0.600 | " \
        "-0.025 | 2 of 2 |"


def test_a_searched_folder_with_other_settings_than_the_regrasp_is_refused():
    recorded = dict(contour="loop", trials=10, seed=0, profile=dict(name="residual"),
                    config=dict(cut=dict(kerf_mm=1.0)))
    same = dict(recorded, contour="arc", config=dict(cut=dict(kerf_mm=1.0, regrasp_s=0.4)))
    rc.check_searched(dict(settings=same), recorded)  # only the regrasp time differs
    with pytest.raises(rc.MdrltError, match="trials"):
        rc.check_searched(dict(settings=dict(same, trials=5)), recorded)
