"""Markdown tables for docs/calibration.md from the JSON lines of scripts/calibrate.py and
scripts/bench_tension_oracle.py (one table per file, with its summary).

Usage: python scripts/calibration_tables.py runs/calib/*.jsonl [--oracle runs/oracle/*.jsonl]
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from calibrate import summarize as calib_summary
from bench_tension_oracle import summarize as oracle_summary
from shapes import berkeley_gains


def _records(path: Path) -> tuple[dict, list[dict]]:
    recs = [json.loads(line) for line in path.read_text().splitlines() if line.strip()]
    return (recs[-1]["settings"] if recs else {}), [r["row"] for r in recs]


def _label(settings: dict) -> str:
    sh, cut = settings.get("sheet") or settings["config"]["sheet"], settings.get("cut") or settings["config"]["cut"]
    mat = sh["material"] + (f", G/E {sh['shear_to_warp']}" if sh["material"] == "woven" else "")
    return f"{mat}, E {sh['young_pa']:g} Pa, blade reach {cut['reach_mm']:g} mm"


def calib_table(path: Path) -> str:
    settings, rows = _records(path)
    ref = berkeley_gains()
    lines = [f"### {_label(settings)} ({path.name}: {settings['candidates']} candidates, "
             f"{settings['trials']} trials)", "",
             "| shape | kind | NTB mm² | SFP mm² | gain | lattice gain | Berkeley SFP gain | NTB frees |",
             "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        b = ref.get(r["shape"], {}).get("sfp", "")
        freed = sum(p >= 2 for p in r["ntb_pieces"])
        lines.append(f"| {r['shape']} | {'closed' if r['closed'] else 'open'} | {r['ntb_mm2']} | "
                     f"{r['sfp_mm2']} | {r['gain']} | {r['gain_lattice']} | {b} | "
                     f"{freed}/{len(r['ntb_pieces'])} |")
    lines += ["", "Summary: `" + json.dumps(calib_summary(rows, ref)) + "`", ""]
    return "\n".join(lines)


def oracle_table(path: Path) -> str:
    settings, rows = _records(path)
    lines = [f"### Oracle, {_label(settings)} ({path.name}: {settings['trials']} trials, "
             f"grid {settings['grid']} x {settings['grid']} of ±{settings['radius_mm']} mm)", "",
             "| shape | NTB | hold (SFP) | best constant | best per stroke | STP | per-stroke vs hold |",
             "| --- | --- | --- | --- | --- | --- | --- |"]
    for r in rows:
        m, s = r["mean_mm2"], r["std_mm2"]
        cell = {k: f"{m[k]} ± {s[k]}" for k in m}
        lines.append(f"| {r['shape']} | {cell['ntb']} | {cell['hold']} | {cell['constant']} | "
                     f"{cell['per_stroke']} | {cell['stp']} | {r['gain_vs_hold']['per_stroke']:+.3f} |")
    lines += ["", "Summary: `" + json.dumps(oracle_summary(rows)) + "`", ""]
    return "\n".join(lines)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("calibration", nargs="*", type=Path)
    ap.add_argument("--oracle", nargs="*", type=Path, default=[])
    args = ap.parse_args()
    print("\n".join([calib_table(p) for p in args.calibration] + [oracle_table(p) for p in args.oracle]))


if __name__ == "__main__":
    main()
