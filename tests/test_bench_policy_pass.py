"""The policy-pass benchmark times both kinds of pass and finds them identical; bad input is
one line, exit 2."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "bench_policy_pass.py"


def bench(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)


def test_times_both_passes_and_finds_them_identical():
    r = bench("--blocks", "1", "--block", "3", "--kind", "gsde")
    assert r.returncode == 0, r.stderr
    out = json.loads(r.stdout)
    assert out["identical"] is True
    assert set(out["median_us_per_pass"]) == {"sb3", "lean"}
    assert all(v > 0 for v in out["median_us_per_pass"].values()) and out["lean_over_sb3"] > 0


def test_bad_input_is_one_line_and_exit_2():
    r = bench("--blocks", "0")
    assert r.returncode == 2 and "Traceback" not in r.stderr
    assert len(r.stderr.strip().splitlines()) == 1, r.stderr
