"""Load contours from testbed names, JSON files and Berkeley `.npz` files; save them as JSON.

JSON: {"name": str (optional, default: the file's stem), "closed": bool, "points": [[x_mm, y_mm],
...]} in sheet mm (origin lower-left). A closed contour MUST repeat its first point at the end
(within 1e-6 mm); otherwise it is rejected with "closed contour does not close", so a truncated
file is never silently closed. A name (a file's stem too) names folders: printable text without
/ or \\, not . or .., at most MAX_NAME_BYTES bytes.

Berkeley `.npz`: `points` (K, 3) or (K, 2) in the 50 x 50 design grid over the whole sheet,
x_mm = gx * width / 49, y_mm = gy * height / 49; closed when the first point equals the last.
`corners` is not needed and ignored.

Every problem raises `ContourError` with one line "<file>: <problem>".
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

from mdrlt.contours.contour import CLOSE_TOLERANCE_MM, Contour
from mdrlt.contours.testbed import get_testbed, testbed_names
from mdrlt.errors import ContourError, MdrltError

#: Berkeley design-grid units per sheet side (grid 0..49 spans the sheet).
BERKELEY_GRID_MAX = 49.0
_SUFFIXES = (".json", ".npz")
MAX_NAME_BYTES = 200


def _err(path: Path | str, problem: str) -> ContourError:
    """The error "<path>: <problem>", always on one line."""
    return ContourError(" ".join(f"{path}: {problem}".split()))


def load_contour(spec: str | Path, sheet_mm: tuple[float, float] = (100.0, 100.0)) -> Contour:
    """A contour from a testbed name ("A" or "a"; scaled from 100 x 100 mm to `sheet_mm`) or a
    `.json` / `.npz` file. A bare word without extension that is no file is a testbed name."""
    sheet_mm = (float(sheet_mm[0]), float(sheet_mm[1]))
    path = Path(spec)
    if isinstance(spec, str) and path.suffix == "" and len(path.parts) == 1 and (
            spec.strip().upper() in testbed_names() or not path.exists()):
        return _testbed_contour(spec, sheet_mm)
    if not path.is_file():
        raise _err(path, "no such file" if not path.exists() else "not a file")
    if path.suffix.lower() == ".json":
        name, closed, pts = _read_json(path)
    elif path.suffix.lower() == ".npz":
        name, closed, pts = _read_npz(path, sheet_mm)
    else:
        raise _err(path, f"unknown contour format {path.suffix or '(no extension)'!r}, "
                         f"expected one of {', '.join(_SUFFIXES)}")
    return Contour(check_name(path, name), pts, closed, sheet_mm, source=str(path))


def _testbed_contour(name: str, sheet_mm: tuple[float, float]) -> Contour:
    c = get_testbed().get(name.strip().upper())
    if c is None:
        raise _err(name, "unknown contour: not a file and not a testbed name "
                         f"(valid names: {', '.join(testbed_names())})")
    if sheet_mm == c.sheet_mm:
        return c
    scale = np.divide(sheet_mm, c.sheet_mm)
    return Contour(c.name, c.points * scale, c.closed, sheet_mm, source=c.source)


def _is_number(v) -> bool:
    return isinstance(v, (int, float)) and not isinstance(v, bool)


def _finite(v) -> bool:
    try:
        return math.isfinite(v)
    except OverflowError:  # an integer too large for a float
        return False


def check_name(path: Path | str, name: str) -> str:
    """A contour's name, which names folders (a reproduction's contours/NAME) and is printed:
    printable text that is a plain file name."""
    if not (name.strip() and name.isprintable() and name not in (".", "..") and
            not set(name) & set("/\\") and len(name.encode()) <= MAX_NAME_BYTES):
        raise _err(path, f"the contour's name {json.dumps(name)[:60]} cannot name a folder: "
                         f"give printable text of at most {MAX_NAME_BYTES} bytes, without / "
                         "or \\, not . or ..")
    return name


def _read_json(path: Path) -> tuple[str, bool, np.ndarray]:
    try:
        data = json.loads(path.read_text(encoding="utf-8"))
    except UnicodeDecodeError as e:
        raise _err(path, f"not a text file ({e.reason})") from None
    except json.JSONDecodeError as e:
        raise _err(path, f"not valid JSON (line {e.lineno} column {e.colno}: {e.msg})") from None
    except ValueError:  # an integer of more digits than Python converts
        raise _err(path, "not valid JSON (a number with too many digits)") from None
    except (OSError, RecursionError) as e:
        raise _err(path, f"cannot read the file ({e})") from None
    if not isinstance(data, dict):
        raise _err(path, "expected a JSON object with keys 'closed' and 'points', "
                         f"got {type(data).__name__}")
    missing = [k for k in ("closed", "points") if k not in data]
    if missing:
        raise _err(path, f"missing key{'s' if len(missing) > 1 else ''} "
                         f"{', '.join(map(repr, missing))}")
    name, closed, raw = data.get("name", path.stem), data["closed"], data["points"]
    if not isinstance(name, str):
        raise _err(path, f"'name' must be a string, got {type(name).__name__}")
    if not isinstance(closed, bool):
        raise _err(path, f"'closed' must be true or false, got {json.dumps(closed)}")
    if not isinstance(raw, list):
        raise _err(path, f"'points' must be a list of [x_mm, y_mm] pairs, got {type(raw).__name__}")
    for k, p in enumerate(raw):
        if not (isinstance(p, list) and len(p) == 2 and all(map(_is_number, p))):
            raise _err(path, f"point {k} must be a pair of numbers [x_mm, y_mm], "
                             f"got {json.dumps(p)}")
        if not all(map(_finite, p)):
            raise _err(path, f"point {k} is not finite (NaN, infinity or a number too large): "
                             f"{json.dumps(p)[:80]}")
    if len(raw) < 2:
        raise _err(path, f"a contour needs at least 2 points, got {len(raw)}")
    pts = np.array(raw, dtype=float)
    gap = float(np.linalg.norm(pts[0] - pts[-1]))
    if closed and gap > CLOSE_TOLERANCE_MM:
        raise _err(path, f"closed contour does not close: its last point {raw[-1]} is {gap:.3g} mm "
                         f"from its first {raw[0]} (repeat the first point at the end)")
    return name, closed, pts


def _read_npz(path: Path, sheet_mm: tuple[float, float]) -> tuple[str, bool, np.ndarray]:
    try:
        with open(path, "rb") as f:
            if f.read(4) != b"PK\x03\x04":
                raise _err(path, "not an .npz archive (no zip signature)")
        with np.load(path, allow_pickle=False) as data:
            if "points" not in data.files:
                raise _err(path, f"missing array 'points' (has: {', '.join(data.files) or 'none'})")
            grid = np.asarray(data["points"])
    except ContourError:
        raise
    except Exception as e:  # any failure to read a corrupt archive becomes one line
        raise _err(path, f"not a readable .npz file ({type(e).__name__}: {e})") from None
    if grid.ndim != 2 or grid.shape[1] not in (2, 3) or grid.dtype.kind not in "iuf":
        raise _err(path, "'points' must be a numeric K x 3 (or K x 2) array, "
                         f"got {grid.dtype} {grid.shape}")
    grid = grid[:, :2].astype(float)
    if len(grid) < 2:
        raise _err(path, f"a contour needs at least 2 points, got {len(grid)}")
    if not np.all(np.isfinite(grid)):
        raise _err(path, "'points' contain NaN or infinite values")
    closed = bool(np.array_equal(grid[0], grid[-1]))
    with np.errstate(over="ignore"):
        pts = grid * np.divide(sheet_mm, BERKELEY_GRID_MAX)
    if not np.all(np.isfinite(pts)):
        raise _err(path, f"'points' lie far outside the 0..{BERKELEY_GRID_MAX:g} design grid")
    return path.stem, closed, pts


def save_contour_json(contour: Contour, path: str | Path) -> Path:
    """Write `contour` as JSON (a closed contour repeats its first point); returns the path."""
    path = Path(path)
    data = {"name": contour.name, "closed": contour.closed,
            "points": [[float(x), float(y)] for x, y in contour.path()]}
    try:
        path.write_text(json.dumps(data, indent=1) + "\n", encoding="utf-8")
    except OSError as e:
        raise MdrltError(f"{path}: cannot write the contour ({e.strerror or e})") from None
    return path
