"""The two shapes of scripts/new_shapes.py: valid contours with more segments than the
testbed's, written as JSON that loads back, and a clear error for an unwritable folder."""

import json
import subprocess
import sys
from pathlib import Path

from mdrlt.contours import load_contour, split_segments

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "new_shapes.py"


def run(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *map(str, args)], capture_output=True,
                          text=True, timeout=120)


def test_written_shapes_load_with_their_segments(tmp_path):
    r = run(tmp_path)
    assert r.returncode == 0, r.stderr
    written = json.loads(r.stdout)["written"]
    shapes = {Path(p).stem: load_contour(p) for p in written}
    assert set(shapes) == {"wave5", "trefoil"}
    assert not shapes["wave5"].closed and shapes["trefoil"].closed
    assert len(split_segments(shapes["wave5"])) == 5
    assert len(split_segments(shapes["trefoil"])) == 4
    first = {p: Path(p).read_text() for p in written}
    assert run(tmp_path).stdout == r.stdout  # written again: the same files, the same text
    assert {p: Path(p).read_text() for p in written} == first


def test_unwritable_folder_is_one_line(tmp_path):
    blocker = tmp_path / "file"
    blocker.write_text("")
    r = run(blocker)
    assert r.returncode == 2
    assert r.stderr.startswith("new_shapes.py: error:") and len(r.stderr.splitlines()) == 1
