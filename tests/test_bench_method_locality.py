"""The locality benchmark times fresh methods only, and bad input is one line, exit 2."""

import json
import subprocess
import sys
from pathlib import Path

SCRIPT = Path(__file__).resolve().parents[1] / "scripts" / "bench_method_locality.py"


def bench(*args):
    return subprocess.run([sys.executable, str(SCRIPT), *args], capture_output=True, text=True)


def test_both_modes_time_each_method_and_a_used_folder_is_refused(tmp_path):
    for mode in ("together", "apart"):
        r = bench("--contour", "H", "--methods", "ntb", "--trials", "1", "--mode", mode,
                  "--out", str(tmp_path / mode))
        assert r.returncode == 0, r.stderr
        out = json.loads(r.stdout)
        assert out["mode"] == mode and out["cpu_s"]["ntb"] > 0
    again = bench("--contour", "H", "--methods", "ntb", "--trials", "1", "--mode", "apart",
                  "--out", str(tmp_path / "apart"))  # its seconds would be the earlier run's
    assert again.returncode == 2 and "not empty" in again.stderr
    assert len(again.stderr.strip().splitlines()) == 1


def test_bad_input_is_one_line_and_exit_2(tmp_path):
    for args in (["--contour", "no_such_shape"], ["--contour", "H", "--trials", "0"]):
        r = bench(*args, "--mode", "apart", "--out", str(tmp_path / "x"))
        assert r.returncode == 2 and "Traceback" not in r.stderr
        assert len(r.stderr.strip().splitlines()) == 1, r.stderr
