"""The blade-lookup benchmark replays a real cut's lookups reproducibly; bad input is one line,
exit 2."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "bench_blade_lookup.py"


def bench(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)


def test_replays_every_lookup_of_the_cut_with_the_same_digest():
    runs = [bench("--contour", "H", "--pinch", "50", "50", "--repeats", "1") for _ in range(2)]
    for r in runs:
        assert r.returncode == 0, r.stderr
    a, b = (json.loads(r.stdout) for r in runs)
    assert a["calls"] > 50 and 0 < a["found"] <= a["calls"] and a["median_us_per_call"] > 0
    assert a["digest"] == b["digest"]  # the same cut, the same lookups, bit for bit


def test_bad_input_is_one_line_and_exit_2():
    for args in (["--contour", "no_such_shape"], ["--repeats", "0"]):
        r = bench(*args)
        assert r.returncode == 2 and "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
