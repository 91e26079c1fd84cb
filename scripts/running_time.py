"""The running time of an `mdrlt reproduce` folder that ran in sittings; prints one JSON object.

Each sitting starts at one of `--starts` (epoch seconds, or a file holding them, as written
by `date +%s > runs/x.start` before the command) and ends at the last file the folder holds
from before the next start (a method result, a search's candidate, `summary.json`): a
stopped sitting's work after that file is lost and redone. `sittings`: each one's start, end, seconds and
method results; `running_s`: their sum (the pauses between sittings left out); `span_s`: the
first start to the last file (pauses included).
Usage: python scripts/running_time.py runs/anchors_timed --starts runs/anchors_timed.start
       runs/anchors_timed.resume_start
"""

from __future__ import annotations

import argparse
import json
from pathlib import Path

from shapes import cli

from mdrlt.errors import MdrltError
from mdrlt.experiments import finished_methods, method_path


def epoch(spec: str) -> float:
    text = Path(spec).read_text() if Path(spec).is_file() else spec
    try:
        return float(text.strip())
    except ValueError:
        raise MdrltError(f"--starts {spec}: neither epoch seconds nor a file holding them") \
            from None


def sittings(folder: Path, starts: list[float]) -> dict:
    """The sittings of `folder` begun at `starts` (see the module's docstring)."""
    results = [method_path(folder, c, m).stat().st_mtime
               for c, by in finished_methods(folder).items() for m in by]
    files = sorted(p.stat().st_mtime for p in Path(folder).rglob("*") if p.is_file())
    if not results:
        raise MdrltError(f"{folder}: no method result yet")
    starts = sorted(starts)
    if starts[0] > min(results):
        raise MdrltError(f"{folder}: a method result predates the first start")
    out = []
    for i, start in enumerate(starts):
        nxt = starts[i + 1] if i + 1 < len(starts) else float("inf")
        mine = [t for t in files if start <= t < nxt]
        end = max(mine, default=start)
        out.append(dict(start=start, end=end, seconds=round(end - start, 1),
                        results=sum(start <= t < nxt for t in results)))
    return dict(sittings=out, running_s=round(sum(s["seconds"] for s in out), 1),
                span_s=round(files[-1] - starts[0], 1),
                finished=(Path(folder) / "summary.json").is_file())


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("folder", type=Path)
    ap.add_argument("--starts", nargs="+", required=True, metavar="EPOCH_OR_FILE")
    args = ap.parse_args()
    print(json.dumps(sittings(args.folder, [epoch(s) for s in args.starts]), indent=1))


if __name__ == "__main__":
    cli(main)
