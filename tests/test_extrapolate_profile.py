"""scripts/extrapolate_profile.py prices every contour at its segment count's measured rate,
brackets an unmeasured count, and refuses folders it cannot price."""

import json
import os
import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import extrapolate_profile as ep  # noqa: E402

from mdrlt.errors import MdrltError  # noqa: E402

#: the dry run's counts: two one-segment contours, one of two and one of four segments
PLAN = {"a": dict(segments=1, policies=50), "b": dict(segments=1, policies=50),
        "c": dict(segments=2, policies=110), "d": dict(segments=4, policies=110)}


def _folder(root: Path, contours: list[str], seconds: float, trained: int,
            done: bool = True) -> Path:
    """A finished reproduce folder that ran `seconds` and trained `trained` SDRLT policies."""
    t0 = 1_000_000.0
    Path(f"{root}.start").write_text(f"{t0:.0f}\n")
    for name in contours:
        d = root / "contours" / name
        for k in range(trained // len(contours)):
            c = d / "search_sdrlt" / "candidates" / f"0_{k:02d}"
            c.mkdir(parents=True)
            (c / "progress.csv").write_text("iteration,wall_s\n1,40.0\n")
            (c / "result.json").write_text("{}")
        (d / "ntb.json").write_text(json.dumps(dict(mean_symmetric_difference_mm2=1.0)))
    last = root / ("summary.json" if done else "table1.md")
    last.write_text(json.dumps(dict(settings=dict(profile="paper", trials=10, seed=0))))
    for p in root.rglob("*"):
        if p.is_file():
            os.utime(p, (t0 + 1, t0 + 1))
    os.utime(last, (t0 + seconds, t0 + seconds))
    return root


@pytest.fixture
def plan(monkeypatch):
    monkeypatch.setattr(ep, "dry_run", lambda contours, profile, trials: dict(per_contour=PLAN))


def test_a_measured_count_prices_its_contours_and_brackets_the_others(tmp_path, plan):
    one = _folder(tmp_path / "one", ["a", "b"], seconds=2000.0, trained=94)
    four = _folder(tmp_path / "four", ["d"], seconds=3300.0, trained=100)
    out = ep.extrapolate([one, four], ["x"], "paper", 10)
    assert out["rates"][1]["s_per_policy"] == 20.0  # 2000 s / the dry run's 100 policies
    assert out["rates"][1]["trained"] == 94 and out["rates"][4]["s_per_policy"] == 30.0
    assert out["per_contour"]["a"]["low_s"] == out["per_contour"]["a"]["high_s"] == 1000
    assert out["per_contour"]["d"]["low_s"] == 3300  # a measured contour: its own time
    c = out["per_contour"]["c"]  # two segments, not measured: between the two rates
    assert (c["low_s"], c["high_s"], c["measured_rate"]) == (2200, 3300, False)
    assert out["low_h"] == round((2000 + 3300 + 2200) / 3600, 2)
    assert out["high_h"] == round((2000 + 3300 + 3300) / 3600, 2)


def test_folders_it_cannot_price_are_refused_with_the_reason(tmp_path, plan):
    mixed = _folder(tmp_path / "mixed", ["a", "c"], seconds=100.0, trained=2)
    with pytest.raises(MdrltError, match="not one count"):
        ep.extrapolate([mixed], ["x"], "paper", 10)
    stray = _folder(tmp_path / "stray", ["z"], seconds=100.0, trained=2)
    with pytest.raises(MdrltError, match="not among --contours"):
        ep.extrapolate([stray], ["x"], "paper", 10)
    one = _folder(tmp_path / "one", ["a"], seconds=100.0, trained=2)
    with pytest.raises(MdrltError, match="ran profile paper with 10 trials, not quick with 10"):
        ep.extrapolate([one], ["x"], "quick", 10)  # priced by another profile's dry run
    running = _folder(tmp_path / "running", ["a"], seconds=100.0, trained=2, done=False)
    with pytest.raises(MdrltError, match="not finished"):
        ep.extrapolate([running], ["x"], "paper", 10)
    bare = _folder(tmp_path / "bare", ["a"], seconds=100.0, trained=2)
    Path(f"{bare}.start").unlink()
    with pytest.raises(MdrltError, match="no bare.start"):
        ep.extrapolate([bare], ["x"], "paper", 10)


def test_the_dry_run_it_reads_is_the_cli_s(tmp_path):
    plan = ep.dry_run(["H"], "paper", 2)["per_contour"]["H"]
    assert plan["segments"] >= 1 and plan["policies"] > 0
    with pytest.raises(MdrltError, match="the dry run failed"):
        ep.dry_run(["no_such_contour"], "paper", 2)
