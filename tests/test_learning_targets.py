"""The learned-tensioning targets table (scripts/learning_targets.py) computes what it reports:
gains over NTB, best-method counts with ties, spreads, SDRLT against SFP at its pinch point."""

import json
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import learning_targets as lt  # noqa: E402

#: mean, std (mm²) per method: shape one has MDRLT-2 and SDRLT tied best, shape two MDRLT-2 best
SHAPES = {"one": dict(ntb=(100, 10), sfp=(60, 4), stp=(70, 6), sdrlt=(50, 8), mdrlt1=(55, 3),
                      mdrlt2=(50, 2)),
          "two": dict(ntb=(200, 20), sfp=(100, 5), stp=(120, 6), sdrlt=(106, 9),
                      mdrlt1=(90, 4), mdrlt2=(80, 1))}


def write_run(root: Path, policies=("candidates/0_00/train/policy.zip",), bases=None,
              only=None, paths=None):
    for name, methods in SHAPES.items():
        methods = {m: v for m, v in methods.items() if only is None or m in only}
        d = root / "contours" / name
        (d / "search_sdrlt").mkdir(parents=True)
        for m, (mean, std) in methods.items():
            pinch = [10.0, 20.0] if m in ("sfp", "sdrlt") else [0.0, 0.0]
            (d / f"{m}.json").write_text(json.dumps(dict(
                mean_symmetric_difference_mm2=mean, std_symmetric_difference_mm2=std,
                pinch_point=pinch)))
        sel = dict(policies=list(policies))
        if bases:  # the finalist's searched base offset, per shape
            sel["base_offsets_mm"] = [bases[name]]
            (d / "search_sdrlt" / "candidates" / "0_00").mkdir(parents=True)
            (d / "search_sdrlt" / "candidates" / "0_00" / "train_base.json").write_text("{}")
        if paths:  # the path it cuts along, per shape
            sel["base_paths_mm"] = [paths[name]]
        (d / "search_sdrlt" / "selection.json").write_text(json.dumps(sel))
    (root / "contours" / "unfinished").mkdir()  # no method finished: left out


def test_the_targets_are_computed_from_the_method_results(tmp_path):
    write_run(tmp_path)
    results = lt.load([tmp_path])
    assert sorted(results) == ["one", "two"]
    lines = lt.targets(results)
    rows = {line.split(" | ")[0].lstrip("| "): line for line in lines if line.startswith("| ")}
    # gains: sdrlt (.5 + .47) / 2, sfp (.4 + .5) / 2; mdrlt2 (.5 + .6) / 2
    assert "+0.485" in rows["sdrlt"] and "+0.450" in rows["sfp"] and "+0.550" in rows["mdrlt2"]
    assert "2 of 2" in rows["mdrlt2"] and "1 of 2" in rows["sdrlt"]  # the tie counts for both
    assert rows["mdrlt2"].endswith("| 1.5 |")  # mean spread
    assert rows["SDRLT ≥ SFP + .05"].endswith("| missed |")  # +.035 over SFP
    assert rows["MDRLT-2 ≥ .55"].endswith("| met |")
    assert rows["MDRLT-2 lowest spread of the learned methods"].endswith("| met |")


def test_sdrlt_against_sfp_counts_wins_and_losses_beyond_the_spread(tmp_path):
    write_run(tmp_path, policies=[None])
    lines, counts = lt.per_shape(lt.load([tmp_path]))
    assert counts == dict(better=1, worse=["two"], held_still=0)  # 106 > 100 + 5
    assert any("| one |" in line and "no (holds still)" in line for line in lines)
    assert "at SFP's pinch point on 2" in lines[-1]
    assert lines[2].endswith("| – | – |")  # no offset search recorded, no policy at SFP's point


def test_a_refused_policy_that_cuts_along_its_path_says_so(tmp_path):
    write_run(tmp_path, policies=[None], paths=dict(one=[[1.0, 0.0], [2.0, 0.0]], two=[]))
    lines, _ = lt.per_shape(lt.load([tmp_path]))
    assert any("| one |" in line and "no (its path)" in line for line in lines)
    assert any("| two |" in line and "no (holds still)" in line for line in lines)


def test_the_base_offsets_sdrlt_searched_are_shown_and_holding_still_counted(tmp_path):
    write_run(tmp_path, bases=dict(one=[0.0, 0.0], two=[2.0, -4.0]))
    lines, counts = lt.per_shape(lt.load([tmp_path]))
    assert counts["held_still"] == 1
    assert any("| two |" in line and line.endswith("| 2, -4 | – |") for line in lines)
    assert lines[-1] == "SDRLT's finalist's base-offset search kept holding still (0, 0) on 1 of 2 shapes."


def refused(argv, monkeypatch, capsys) -> str:
    """Run the script's command line on `argv`: exit 2 with one line on stderr."""
    monkeypatch.setattr(sys, "argv", ["learning_targets.py", *argv])
    with pytest.raises(SystemExit) as e:
        lt.cli(lt.main)
    err = capsys.readouterr().err
    assert e.value.code == 2 and len(err.strip().splitlines()) == 1
    return err


def test_folders_without_a_finished_contour_are_refused(tmp_path, monkeypatch, capsys):
    (tmp_path / "contours" / "pts_1").mkdir(parents=True)
    (tmp_path / "contours" / "pts_1" / "ntb.json").write_text("{damaged")  # not finished
    assert "no contour with NTB, SFP and SDRLT" in refused([str(tmp_path)], monkeypatch, capsys)


def test_a_folder_that_is_not_a_reproduction_is_named(tmp_path, monkeypatch, capsys):
    assert "nowhere" in refused([str(tmp_path / "nowhere")], monkeypatch, capsys)


def test_contours_can_be_restricted_to_a_subset(tmp_path, monkeypatch, capsys):
    write_run(tmp_path)
    monkeypatch.setattr(sys, "argv", ["learning_targets.py", str(tmp_path), "--contours", "two"])
    lt.main()
    out = capsys.readouterr().out
    assert out.startswith("1 contours: two") and "| one |" not in out


def test_the_gate_counts_selection_trials_won_by_kept_and_refused_finalists(tmp_path):
    """A finalist is kept where it beats its start on the nominal episode and on the selection
    trials' mean; `won` counts trials cut better than the start on the same trial."""
    write_run(tmp_path)

    def finalist(contour, method, name, trained, start, nominal=(1.0, 2.0), still=None,
                 run="train"):
        d = tmp_path / "contours" / contour / f"search_{method}" / "candidates" / name
        (d / run).mkdir(parents=True)
        (d / "result.json").write_text(json.dumps(dict(score_mm2=nominal[1], unstable=False)))
        (d / run / "result.json").write_text(json.dumps(dict(
            score_mm2=nominal[0], unstable=False, selection_mm2=sum(trained) / len(trained),
            selection_trials_mm2=trained, untrained_selection_mm2=sum(start) / len(start),
            untrained_selection_trials_mm2=start,
            **({} if still is None else dict(still_selection_mm2=still)))))

    finalist("one", "sdrlt", "0_03", [1, 2, 9], [2, 3, 4])  # wins 2 of 3, mean 4 = 3: refused
    finalist("two", "sdrlt", "0_01", [1, 2, 3], [2, 3, 4])  # 3 of 3, kept
    finalist("two", "mdrlt1", "1_02", [1, 2, 3], [2, 3, 4], nominal=(3.0, 2.0))  # nominal lost
    # fine-tuned from the shared policy: beats it, but holding still beats both
    finalist("two", "mdrlt2", "0_04", [1, 2, 3], [2, 3, 4], still=1.5, run="finetune")
    results = lt.load([tmp_path])
    assert results["one"]["sdrlt"]["gate"] == [dict(candidate="0_03", kept=False, won=2,
                                                   trials=3, fine_tuned=False, held_still=False)]
    rows = {line.split(" | ")[0].lstrip("| "): line for line in lt.gate_lines(results)}
    assert rows["sdrlt"] == "| sdrlt | 2 | 0 | 1 | 1 × 3 | 1 × 2 | 0 |"
    assert rows["mdrlt1"] == "| mdrlt1 | 1 | 0 | 0 | – | 1 × 3 | 0 |"
    assert rows["mdrlt2"] == "| mdrlt2 | 1 | 1 | 0 | – | 1 × 3 | 1 |"


def test_a_run_of_some_methods_measures_the_targets_it_can(tmp_path):
    """NTB, SFP and SDRLT only: their rows and SDRLT's target; the MDRLT targets not measured,
    and the best-method count among the methods that ran."""
    write_run(tmp_path, only=("ntb", "sfp", "sdrlt"))
    results = lt.load([tmp_path])
    assert sorted(results) == ["one", "two"]
    rows = {line.split(" | ")[0].lstrip("| "): line for line in lt.targets(results)
            if line.startswith("| ")}
    assert "+0.485" in rows["sdrlt"] and "mdrlt2" not in rows
    assert "1 of 2" in rows["sdrlt"] and "1 of 2" in rows["sfp"]  # best of the three
    assert rows["SDRLT ≥ SFP + .05"].endswith("| missed |")
    assert rows["MDRLT-2 ≥ .55"].endswith("| not measured (not every method ran) |")
    assert rows["MDRLT-1 not above SDRLT by more than .05"].endswith("not every method ran) |")
    assert lt.gate_lines(results)[2].startswith("| sdrlt |") and len(lt.gate_lines(results)) == 5


def test_a_paper_search_shows_its_policy_at_sfps_point_and_no_offset_search(tmp_path):
    write_run(tmp_path, bases=None)
    for name, score in (("one", 71.5), ("two", 130.25)):
        cands = tmp_path / "contours" / name / "search_sdrlt" / "candidates"
        for c, pinch, mm2, training in (("0_00", [10.0, 20.0], 99.0, None),  # held still
                                        ("0_01", [30.0, 5.0], 40.0, dict(iterations=20)),
                                        ("0_02", [10.0, 20.0], score, dict(iterations=20))):
            (cands / c).mkdir(parents=True)
            (cands / c / "result.json").write_text(json.dumps(dict(
                pinch_mm=pinch, score_mm2=mm2, training=training)))
        sel = cands.parent / "selection.json"
        sel.write_text(json.dumps(dict(json.loads(sel.read_text()), base_offsets_mm=[[0, 0]])))
    lines, counts = lt.per_shape(lt.load([tmp_path]))
    assert lines[2].endswith("| – | 71.5 |") and lines[3].endswith("| – | 130.2 |")
    assert counts["held_still"] == 0  # (0, 0) but never searched: not "kept holding still"
