"""scripts/pin_subsets.py: the nominal cuts with subsets of MDRLT-2's pins, and their table."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import pin_subsets as ps  # noqa: E402

from mdrlt.config import Config  # noqa: E402
from mdrlt.contours import load_contour, split_segments  # noqa: E402
from mdrlt.contours.segments import joint_points  # noqa: E402
from mdrlt.errors import MdrltError  # noqa: E402
from mdrlt.search.candidates import fixed_pins  # noqa: E402
from mdrlt.sim.simulator import CuttingSim  # noqa: E402


def _folder(tmp_path, config_dict, pins):
    """A reproduction folder with H's trial means and an MDRLT-2 manifest holding `pins`."""
    h = load_contour("H")
    d = tmp_path / "contours" / "H"
    (d / "search_mdrlt2").mkdir(parents=True)
    for m, v in dict(ntb=47.0, sfp=36.0, mdrlt1=26.0, mdrlt2=19.0).items():
        (d / f"{m}.json").write_text(json.dumps(dict(
            mean_symmetric_difference_mm2=v, **({"pinch_point": [50.0, 80.0]} if m == "sfp" else {}))))
    (d / "search_mdrlt2" / "manifest.json").write_text(json.dumps(dict(
        contour="H", contour_points=h.points.tolist(), closed=h.closed, order=[0, 1], reversed=False,
        fixed_pins=pins, config=config_dict)))
    return tmp_path


def test_each_subset_of_pins_is_cut_and_a_pin_changes_the_cut(tmp_path):
    config = Config()
    sim = CuttingSim(config.nominal())
    h = load_contour("H")
    pins = [sim.mesh.rest_mm[v].tolist() for v in
            fixed_pins(h, joint_points(h, split_segments(h)), sim.mesh)]
    folder = _folder(tmp_path, json.loads(json.dumps(config.to_dict())), pins)
    results = ps.finished_methods(folder)["H"]
    row = ps.contour_row(folder, "H", results, sim, config)
    assert row["pins"] == 1 and (row["m1"], row["m2"]) == (26.0, 19.0)
    assert set(row) >= {"ntb()", "ntb(0,)", "hold()", "hold(0,)"}
    assert row["ntb()"] != row["ntb(0,)"]  # the pin holds the sheet: another cut
    assert row["hold()"] != row["ntb()"]  # and so does the gripper

    other = Config().with_sheet(young_pa=1.0e5)
    with pytest.raises(MdrltError, match="other physics"):
        ps.contour_row(_folder(tmp_path / "b", json.loads(json.dumps(other.to_dict())), pins),
                       "H", results, sim, config)
    assert ps.contour_row(_folder(tmp_path / "c", json.loads(json.dumps(config.to_dict())), []),
                          "H", results, sim, config) is None  # no pins: nothing to test
    unfinished = {m: r for m, r in results.items() if m != "mdrlt1"}
    assert ps.contour_row(folder, "H", unfinished, sim, config) is None


def test_markdown_counts_where_all_pins_against_none_agrees_with_the_trials():
    rows = [dict(contour="X", pins=1, m1=40.0, m2=50.0,  # the pin hurt: NTB says so, hold not
                 **{"ntb()": 70.0, "ntb(0,)": 90.0, "hold()": 60.0, "hold(0,)": 55.0}),
            dict(contour="Y", pins=2, m1=40.0, m2=20.0,  # the pins helped: both say so
                 **{"ntb()": 90.0, "ntb(0,)": 60.0, "ntb(1,)": 50.0, "ntb(0, 1)": 50.0,
                    "hold()": 80.0, "hold(0,)": 50.0, "hold(1,)": 70.0, "hold(0, 1)": 45.0})]
    table = ps.markdown(rows)
    assert "| X | 1 | 40.0 | 50.0 | **no** | 70.0 / 90.0 / () 70.0 | 60.0 / 55.0 / (0,) 55.0 |" in table
    assert "/ (0, 1) 50.0 |" in table  # a tie keeps more pins
    assert "ntb: all pins vs none agrees with the trials on 2 of 2" in table
    assert "hold: all pins vs none agrees with the trials on 1 of 2 (12 nominal cuts)" in table
    with pytest.raises(MdrltError, match="not a line that pin_subsets.py wrote"):
        ps.markdown([dict(contour="X", score=1.0)])


def _exits_2(monkeypatch, capsys, main, *argv) -> str:
    monkeypatch.setattr(sys, "argv", ["script.py", *map(str, argv)])
    with pytest.raises(SystemExit) as e:
        ps.cli(main)
    assert e.value.code == 2
    return capsys.readouterr().err


def test_bad_input_is_one_line_and_exit_2(tmp_path, capsys, monkeypatch):
    import pin_subset_search as pss
    assert "not a `mdrlt reproduce` folder" in _exits_2(monkeypatch, capsys, ps.main, tmp_path)
    folder = _folder(tmp_path / "a", json.loads(json.dumps(Config().to_dict())), [])
    assert "no contour Q in" in _exits_2(monkeypatch, capsys, ps.main, folder, "--contours", "Q")
    assert "No such file" in _exits_2(monkeypatch, capsys, ps.main, "--markdown", tmp_path / "x")
    out = ["--out", tmp_path / "s"]
    assert "H has 1 joint areas" in _exits_2(monkeypatch, capsys, pss.main, "H", "1", *out)
    assert "joint numbers like 0,2,3" in _exits_2(monkeypatch, capsys, pss.main, "H", "a", *out)
    assert "no such file" in _exits_2(monkeypatch, capsys, pss.main, "nope.npz", "0", *out)
    assert not (tmp_path / "s").exists()  # nothing was searched
