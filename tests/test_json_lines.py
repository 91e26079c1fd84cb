"""The scripts' resumable JSON-lines store finds its rows again (settings with tuples, as
`Config.to_dict()` gives them, read back as lists)."""

import sys
from pathlib import Path

from mdrlt.config import Config

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "scripts"))
from shapes import JsonLines  # noqa: E402


def test_rows_are_found_again_under_the_same_settings(tmp_path):
    out = tmp_path / "rows.jsonl"
    settings = dict(config=Config().to_dict(), radii_mm=(0.5, 1.0))
    JsonLines(out, settings).add(dict(shape="pts_9", score=1.0))
    again = JsonLines(out, settings)
    assert again.done == {"pts_9": dict(shape="pts_9", score=1.0)}
    again.add(dict(shape="pts_9", score=2.0))  # already there: not appended twice
    assert len(out.read_text().splitlines()) == 1
    assert JsonLines(out, {**settings, "radii_mm": (2.0,)}).done == {}  # other settings
