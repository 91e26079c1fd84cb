"""scripts/compare_reproductions.py: which baselines moved beyond the reference's trial spread."""

import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import compare_reproductions as cr  # noqa: E402


def result(mean, std):
    return dict(mean_symmetric_difference_mm2=mean, std_symmetric_difference_mm2=std)


def test_a_mean_moved_by_more_than_the_old_std_is_beyond_the_spread():
    old = {("A", "ntb"): result(100.0, 10.0), ("B", "ntb"): result(50.0, 2.0),
           ("A", "sfp"): result(40.0, 0.0), ("B", "sfp"): result(30.0, 0.0)}
    new = {("A", "ntb"): result(109.0, 1.0), ("B", "ntb"): result(53.0, 2.0),
           ("A", "sfp"): result(40.0, 5.0), ("B", "sfp"): result(30.5, 0.0)}
    beyond, largest = cr.spread(old, new, sorted(old))
    assert beyond == {"ntb": ["B"], "sfp": ["B"]}  # 1.5 stds; any move from a zero std
    assert largest == {"ntb": 1.5, "sfp": None}  # unbounded, and JSON has no inf
    assert cr.shift_in_std(old["A", "ntb"], new["A", "ntb"]) == 0.9
    assert cr.shift_in_std(old["A", "sfp"], new["A", "sfp"]) == 0.0


def test_each_method_counts_the_means_that_fell_and_rose():
    old = {("A", "ntb"): result(100.0, 1.0), ("B", "ntb"): result(50.0, 1.0),
           ("C", "ntb"): result(20.0, 1.0), ("A", "sfp"): result(40.0, 1.0)}
    new = {("A", "ntb"): result(90.0, 1.0), ("B", "ntb"): result(50.0, 1.0),
           ("C", "ntb"): result(21.0, 1.0), ("A", "sfp"): result(40.0, 1.0)}
    assert cr.moved(old, new, sorted(old)) == ({"ntb": 1, "sfp": 0}, {"ntb": 1, "sfp": 0})
