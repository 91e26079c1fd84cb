"""scripts/gate_accuracy.py cuts each SDRLT finalist's options on the evaluation trials: the
option the search chose cuts exactly as the reproduction did, and its table ranks the rules
by the options they pick."""

import json
import sys
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from mdrlt import experiments, registry
from mdrlt.config import Config
from mdrlt.contours import load_contour
from mdrlt.search import multipoint
from tests.test_path_start import PROFILE, VARIED

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import gate_accuracy  # noqa: E402
from shapes import recorded_contour  # noqa: E402


def test_each_option_is_cut_on_the_evaluation_trials_and_the_chosen_one_as_reproduced(
        tmp_path, monkeypatch):
    monkeypatch.setitem(multipoint.PROFILES, "tiny_pathstart", replace(PROFILE, path_start=True))
    monkeypatch.setitem(registry.BASELINE_CANDIDATES, "tiny_pathstart", 2)
    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path / "cache"))
    monkeypatch.setattr(gate_accuracy, "Config", lambda: VARIED)  # the run's physics
    out = tmp_path / "run"
    experiments.reproduce([load_contour("H")], out, profile="tiny_pathstart", trials=2,
                          workers=1, config=VARIED, quiet=True, methods=("sfp", "sdrlt"))
    (name, cand), = gate_accuracy.finalist_jobs(out)  # 1 finalist
    row = gate_accuracy.measure((str(out), name, str(cand), 1))
    assert set(row["evaluation_mm2"]) <= set(gate_accuracy.OPTIONS)
    assert all(len(v) == 2 for v in row["evaluation_mm2"].values())
    assert row["matches_reproduction"] is True
    assert row["gate"] in row["evaluation_mm2"]
    more = row["more_selection"]  # 2 stored selection trials and 1 more of each option
    assert more["trials"] == 3 and more["gate"] in row["evaluation_mm2"]
    assert more["scores"]["trained"][0] == row["scores"]["trained"][0]  # the same nominal
    assert any("gate, 3 selection trials" in line for line in gate_accuracy.summary([row]))


def _row(gate, scores, evals):
    return dict(gate=gate, scores=scores, evaluation_mm2=evals)


def test_the_table_counts_the_picks_that_were_best_and_those_worse_beyond_the_spread():
    rows = [_row("base", dict(trained=(1.0, 5.0), base=(2.0, 4.0), still=(3.0, 6.0)),
                 dict(trained=[10.0, 12.0], base=[8.0, 8.0], still=[20.0, 20.0])),
            _row("trained", dict(trained=(1.0, 3.0), base=(None, None), still=(2.0, 4.0)),
                 dict(trained=[10.0, 10.0], still=[5.0, 7.0]))]
    assert gate_accuracy._best(rows[0], 0) == "trained" and gate_accuracy._best(rows[0], 1) == \
        "base"
    lines = {line.split(" | ")[0][2:]: line for line in gate_accuracy.summary(rows)[2:]}
    assert "| 1 of 2 | 1 |" in lines["gate"]  # picked the best once; 10 vs 6 ± 1 once
    assert "| 0 of 2 | 2 |" in lines["nominal"]  # 11 vs 8 ± 0, 10 vs 6 ± 1
    assert "| 2 of 2 | 0 |" in lines["best (the evaluation trials)"]
    assert lines["trained"].split(" | ")[1] == f"{(11.0 + 10.0) / 2:.2f}"
    rows[0]["evaluation_mm2"]["trained"] = [8.0, 8.0]  # a tie with its base: both are best
    assert "| 2 of 2 |" in gate_accuracy.summary(rows[:1] * 2)[2]


def test_no_finalist_is_a_clear_error(tmp_path):
    (tmp_path / "contours").mkdir()
    with pytest.raises(SystemExit) as e:
        sys.argv = ["gate_accuracy.py", str(tmp_path)]
        gate_accuracy.cli(gate_accuracy.main)
    assert e.value.code == 2


def test_a_recorded_contour_is_the_exact_testbed_contour_its_rounded_points_name():
    exact = load_contour("B")
    record = dict(contour="B", closed=True, config=json.loads(json.dumps(Config().to_dict())),
                  contour_points=np.round(exact.points, 6).tolist())
    assert np.array_equal(recorded_contour(record, Config()).points, exact.points)
    record["contour_points"][0][0] += 0.5  # not B's points: the recorded ones
    got = recorded_contour(record, Config())
    assert got.points[0][0] == record["contour_points"][0][0]


def test_the_final_phase_is_measured_by_the_chosen_finalist_against_the_best_one():
    a = dict(shape="run/H/0_00", gate="trained", matches_reproduction=True,
             evaluation_mm2=dict(trained=[10.0], still=[9.0]))
    b = dict(shape="run/H/0_01", gate="trained", evaluation_mm2=dict(trained=[8.0], still=[7.0]))
    line = gate_accuracy.final_phase([a, b])
    assert "on 0 of 1 contours" in line and "2.00 mm² above that best" in line
    assert "3.00 above the best option" in line
    assert "on 1 of 1" in gate_accuracy.final_phase([a])
