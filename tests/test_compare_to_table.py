"""scripts/compare_to_table.py: a run's means against a table REPRODUCTION.md recorded."""

import sys
from pathlib import Path

import pytest

from mdrlt.errors import MdrltError
from tests.test_learning_targets import write_run

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
import compare_to_table as ct  # noqa: E402

TABLE = """# Reproduction

## Profile `x` on the testbed

| method | mean improvement over NTB |
| --- | --- |
| NTB | +0.000 |

| contour | NTB | SFP | STP | SDRLT | MDRLT-1 | MDRLT-2 |
| --- | --- | --- | --- | --- | --- | --- |
| one | 100.0 ± 1.0 | 60.0 ± 1.0 | 70.0 ± 1.0 | **50.0 ± 1.0** | 55.0 ± 1.0 | **50.0 ± 1.0** |
| two | 200.0 ± 1.0 | 100.0 ± 1.0 | 120.0 ± 1.0 | 106.0 ± 1.0 | 91.5 ± 1.0 | **80.0 ± 1.0** |
| three | 1.0 ± 1.0 | 1.0 ± 1.0 | 1.0 ± 1.0 | 1.0 ± 1.0 | 1.0 ± 1.0 | 1.0 ± 1.0 |

## Profile `y` on the anchors
"""


def test_the_means_that_differ_from_the_table_are_listed(tmp_path):
    write_run(tmp_path)  # two's MDRLT-1 is 90, the table's 91.5; "three" is not in the run
    got = ct.compare(tmp_path, ct.table_means(TABLE, "`x`"))
    assert got["compared"] == 12 and got["same"] == 11
    assert got["different"] == [dict(contour="two", method="mdrlt1", table_mm2=91.5,
                                     run_mm2=90.0)]
    assert got["different_by_method"] == {"mdrlt1": 1}


def test_a_missing_section_or_table_is_a_clear_error(tmp_path):
    with pytest.raises(MdrltError, match="no section"):
        ct.table_means(TABLE, "`z`")
    with pytest.raises(MdrltError, match="no per-contour table"):
        ct.table_means(TABLE, "`y`")
    with pytest.raises(MdrltError, match="no finished result"):
        (tmp_path / "contours").mkdir()
        ct.compare(tmp_path, ct.table_means(TABLE, "`x`"))
