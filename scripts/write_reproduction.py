"""Write REPRODUCTION.md from `mdrlt reproduce` output folders (regenerate, never hand-edit).

Usage: python scripts/write_reproduction.py DIR [DIR ...] [--out REPRODUCTION.md]
(one section per `mdrlt reproduce` folder, titled by its profile and contours)
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from mdrlt.config import CutConfig
from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, profile_settings, recorded_regrasp_s
from mdrlt.registry import LABELS, METHODS, PROFILES
from mdrlt.rundir import differences, finished
from shapes import cli

#: the seed's published relative improvements over NTB (Berkeley result notebook for SFP, STP,
#: SDRLT over its 14 shapes; the MDRLT paper for MDRLT-2), see ../shared/anchor-contours/README.md
SEED = dict(sfp=0.316, stp=0.053, sdrlt=0.423, mdrlt2=0.55)


def summary(folder: Path) -> dict:
    """A finished reproduction's summary.json; MdrltError if `folder` holds none."""
    s = finished(Path(folder) / "summary.json")
    if not s or not {"settings", "contours", "methods", "overall"} <= set(s):
        raise MdrltError(f"{folder}: not a finished `mdrlt reproduce` folder (no readable "
                         "summary.json)")
    return s


def made_with(folder: Path) -> str:
    """", on MuJoCo V (CPU)" as the contours' settings records recorded it (the learned methods'
    results depend on both), or "" where they do not say."""
    versions = {json.dumps({k: (finished(p) or {}).get("versions", {}).get(k)
                            for k in ("mujoco", "cpu")})
                for p in (folder / "contours").glob("*/settings.json")}
    if len(versions) != 1:
        return ""
    v = json.loads(versions.pop())
    return f", on MuJoCo {v['mujoco']} ({v['cpu']})" if v["mujoco"] and v["cpu"] else ""


def section(title: str, folder: Path) -> str:
    s = summary(folder)
    st, ov = s["settings"], s["overall"]
    rows = ["| method | mean improvement over NTB | seed's | closed | open | mean spread over "
            "trials (mm²) | mean score (mm²) | best on |",
            "| --- | --- | --- | --- | --- | --- | --- | --- |"]
    for m in s["methods"]:
        o = ov[m]
        seed = f"{SEED[m]:+.3f}" if m in SEED else ("0 (reference)" if m == "ntb" else "n/a")
        kinds = " | ".join("–" if o.get(f"mean_improvement_{k}") is None
                           else f"{o[f'mean_improvement_{k}']:+.3f}" for k in ("closed", "open"))
        rows.append(f"| {LABELS[m]} | {o['mean_improvement_over_ntb']:+.3f} ± "
                    f"{o['std_improvement_over_ntb']:.3f} | {seed} | {kinds} | {o['mean_spread_mm2']:.1f} "
                    f"| {o['mean_score_mm2']:.1f} | {o['best_on']} of {len(s['contours'])} |")
    order = sorted(s["methods"], key=lambda m: ov[m]["mean_score_mm2"], reverse=True)
    most_reliable = min(s["methods"], key=lambda m: ov[m]["mean_spread_mm2"])
    table = (folder / "table1.md").read_text().split("\n\nEvery trial:")[0]
    return "\n".join([
        f"## {title}", "",
        f"Folder `{folder}`: profile `{st['profile']}`, {st['trials']} trials, seed {st['seed']}, "
        f"contours {', '.join(s['contours'])}{made_with(folder)}.", "",
        *rows, "",
        "Ordering by mean score (worst to best): " + " < ".join(LABELS[m] for m in order)
        + f". Lowest spread: {LABELS[most_reliable]}.", "",
        table, "",
        f"Figures: `{folder / 'fig8.png'}`, `{folder / 'fig9.png'}`.", ""])


def _relative(folder: str) -> str:
    """A recorded folder as a path from here where it lies below here (commands to copy)."""
    path = Path(folder)
    return str(path.relative_to(Path.cwd())) if path.is_relative_to(Path.cwd()) else folder


def profile_name(recorded: dict) -> str:
    """The profile that runs today as the `recorded` one did: its own name while that profile
    is unchanged, else a profile whose sizes are the recorded ones (the recorded name if
    none is)."""
    same = [p for p in PROFILES if set(differences(recorded, profile_settings(p))) <= {"name"}]
    return recorded["name"] if recorded["name"] in same or not same else same[0]


def command(folder: Path) -> str:
    """The `mdrlt reproduce` command that made `folder` (contours by name or file), after those
    of the folders it reused results (or trained candidates) from; or, for a folder pooled by
    `scripts/merge_reproductions.py`, its parts' commands and the merge (each command once,
    where two folders it reused share one)."""
    s = summary(folder)
    st, names = s["settings"], list(s["contours"])
    if st.get("merged_from"):
        return "\n".join([*(command(Path(f)) for f in st["merged_from"]),
                          "python scripts/merge_reproductions.py "
                          f"{' '.join(st['merged_from'])} --out {folder}"])
    results = [r for by in finished_methods(folder, s["methods"]).values() for r in by.values()]
    reused = sorted({_relative(r[k]) for r in results for k in ("reused_from", "candidates_from")
                     if k in r})
    settings = [finished(p) for p in sorted((folder / "contours").glob("*/settings.json"))]
    regrasp = recorded_regrasp_s(settings[0]) if settings and settings[0] else CutConfig.regrasp_s
    profile = profile_name(settings[0]["profile"]) if settings and settings[0] else st["profile"]
    options = "".join([
        "" if s["methods"] == list(METHODS) else f" --methods {' '.join(s['methods'][1:])}",
        "" if regrasp == CutConfig.regrasp_s else f" --regrasp-s {regrasp:g}",
        f" --reuse {' '.join(reused)}" if reused else ""])
    testbed = [chr(c) for c in range(ord("A"), ord("O"))]
    berkeley = all(n.startswith("pts_") for n in names)
    contours = "testbed" if names == testbed else \
        "../shared/anchor-contours" if berkeley and len(names) == 14 else \
        " ".join(f"../shared/anchor-contours/{n}.npz" if berkeley else n for n in names)
    return _once([*(command(Path(f)) for f in reused),
                  f"mdrlt reproduce --contours {contours} --profile {profile} "
                  f"--trials {st['trials']} --seed {st['seed']}{options} --out {folder}"])


def _once(commands) -> str:
    """Commands (each possibly several lines) as lines, each line once, in first order."""
    return "\n".join(dict.fromkeys(line for c in commands for line in c.splitlines()))


def title(folder: Path) -> str:
    s = summary(folder)
    names = list(s["contours"])
    what = "the testbed A–N" if names and names[0] == "A" and len(names) == 14 else \
        ("the 14 Berkeley anchor shapes" if all(n.startswith("pts_") for n in names)
         and len(names) == 14 else ", ".join(names))
    return f"Profile `{s['settings']['profile']}` on {what}"


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folders", type=Path, nargs="+")
    ap.add_argument("--discussion", type=Path, default=Path("docs/reproduction-discussion.md"),
                    help="hand-written discussion appended as is")
    ap.add_argument("--out", type=Path, default=Path("REPRODUCTION.md"))
    args = ap.parse_args()
    parts = ["# Reproduction of the seed's evaluation", "",
             "Generated by `scripts/write_reproduction.py` from `mdrlt reproduce` output; do not "
             "edit by hand.", "",
             "```bash",
             _once(command(f) for f in args.folders),
             "python scripts/write_reproduction.py " + " ".join(map(str, args.folders)),
             "```", "",
             "Relative improvement over NTB per contour = (NTB mean − method mean) / NTB mean, "
             "averaged over contours (± std over contours); spread = std of the symmetric "
             "difference over a contour's trials, averaged over contours. The seed's numbers "
             "use its lattice score on its own testbed, ours the symmetric difference (mm²) on "
             "ours: compare orderings and sizes, not digits.", "",
             *(section(title(f), f) for f in args.folders)]
    if args.discussion.exists():
        parts.append(args.discussion.read_text())
    args.out.write_text("\n".join(parts))
    print(args.out)


if __name__ == "__main__":
    cli(main)
