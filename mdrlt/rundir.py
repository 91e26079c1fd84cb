"""Output paths checked before any work starts, and run directories that record the settings
that produced them and refuse to be resumed with other ones.

A run directory (train, search, one contour of a reproduction) holds a settings record
(`settings.json`; a training run's is its `config.json`). A new or empty folder gets one; a
folder that recorded the same settings resumes; one that recorded others is refused with
`MdrltError` naming the differing keys, before anything there changes, unless `overwrite`
empties it first. The code's versions are recorded too; of them only the physics engine's
(`COMPARED_VERSIONS`) is compared: a new commit of mdrlt, torch or SB3 may resume an old run,
another MuJoCo moves every episode's result. A folder with files but no record is no run
directory and never emptied.
"""

from __future__ import annotations

import json
import os
import shutil
import tempfile
from dataclasses import asdict
from pathlib import Path
from typing import Mapping

import numpy as np

from mdrlt.errors import MdrltError

SETTINGS = "settings.json"
#: of a record's `versions`, the ones compared where both records hold them
COMPARED_VERSIONS = ("mujoco",)
_MISSING = object()
#: what `mdrlt cut --run` reads from a search directory
SEARCH_RECORDS = {"selection.json": ("variant", "contour", "pinch_points", "policies"),
                  "manifest.json": ("order", "reversed", "fixed_pins")}


def write_json(path: Path, obj):
    """Write JSON atomically (a temporary file, then renamed)."""
    tmp = path.with_name(f".{path.name}.tmp")
    tmp.write_text(json.dumps(obj, indent=1))
    os.replace(tmp, path)


def read_record(path: Path) -> dict:
    """A JSON object from `path`; MdrltError naming the file if it is missing or damaged."""
    try:
        obj = json.loads(Path(path).read_text())
    except FileNotFoundError:
        raise MdrltError(f"{path}: no such file") from None
    except OSError as e:
        raise MdrltError(f"{path}: cannot be read ({e.strerror or e})") from None
    except ValueError:
        obj = None
    if not isinstance(obj, dict):
        raise MdrltError(f"{path}: is damaged (not a JSON object)")
    return obj


def finished(path: Path) -> dict | None:
    """A finished job's JSON result, or None if it is missing or damaged (then it is redone)."""
    try:
        return read_record(path)
    except MdrltError:
        return None


# ---------------------------------------------------------------- output paths
def _lock_file(result: Path) -> Path:
    return result.with_name(f".{result.stem}.lock")


def lock(result: Path) -> bool:
    """Take the job whose result is `result` for this process, so that no other process of
    the run starts it too; False if one holds it. A lock outlives a stopped run: a run clears
    its folders' locks before it starts (`clear_locks`)."""
    path = _lock_file(result)
    path.parent.mkdir(parents=True, exist_ok=True)
    try:
        fd = os.open(path, os.O_CREAT | os.O_EXCL | os.O_WRONLY)
    except FileExistsError:
        return False
    with os.fdopen(fd, "w") as f:
        f.write(f"{os.getpid()}\n")
    return True


def locked(result: Path) -> bool:
    return _lock_file(result).exists()


def unlock(result: Path):
    _lock_file(result).unlink(missing_ok=True)


def clear_locks(folder: Path):
    """Remove the locks a stopped run left in `folder` (`lock`)."""
    for path in Path(folder).glob(".*.lock"):
        path.unlink(missing_ok=True)


def check_path(path, what: str) -> Path:
    """`path` if the system can look it up (it need not exist); else MdrltError naming why
    not: a name too long, a loop of links, a folder we may not search."""
    try:
        os.stat(path)
    except (FileNotFoundError, NotADirectoryError):
        pass
    except OSError as e:
        raise MdrltError(f"{what} {os.fsdecode(path)}: {e.strerror or e}") from None
    return Path(path)


def _writable(folder: Path, what: str):
    try:
        with tempfile.TemporaryFile(dir=folder):
            pass
    except OSError as e:
        raise MdrltError(f"{what}: cannot write in {folder} ({e.strerror or e})") from None


def check_out_file(path, flag: str) -> Path:
    """An output file's path: not a folder, in an existing folder we can write in."""
    p = check_path(path, flag)
    if p.is_dir():
        raise MdrltError(f"{flag} {p}: is a folder; name a file")
    if not p.parent.is_dir():
        raise MdrltError(f"{flag} {p}: no such folder {p.parent}")
    _writable(p.parent, f"{flag} {p}")
    return p


def check_out_dir(path, flag: str = "--out") -> Path:
    """An output folder's path: a folder or not there yet (then its nearest existing parent
    is a folder we can write in); nothing is created."""
    p = check_path(path, flag)
    existing = next(a for a in (p, *p.parents) if os.path.lexists(a) or a == a.parent)
    if not existing.is_dir():
        what = "a link to nothing" if existing.is_symlink() and not existing.exists() else "a file"
        raise MdrltError(f"{flag} {p}: {'is' if existing == p else f'{existing} is'} {what}, "
                         "not a folder")
    _writable(existing, f"{flag} {p}")
    return p


# ------------------------------------------------------------- run directories
def record(obj) -> dict:
    """A settings dataclass as run directories record them: `asdict`, less the fields of its
    `LATER_FIELDS` while they hold the value runs recorded without them had (fields added
    later: those runs still resume)."""
    out = asdict(obj)
    for name, old in getattr(obj, "LATER_FIELDS", {}).items():
        if getattr(obj, name) == old:
            out.pop(name)
    return out


def contour_settings(contour, **settings) -> dict:
    """The settings of a run on `contour`: its name and exact shape, and `settings`."""
    return dict(contour=contour.name, contour_points=np.round(contour.points, 6).tolist(),
                closed=contour.closed, **settings)


def differences(recorded, settings, prefix: str = "") -> list[str]:
    """Dotted keys whose values differ (nested dicts compared key by key); of two records'
    `versions`, only the `COMPARED_VERSIONS` both hold."""
    if not (isinstance(recorded, dict) and isinstance(settings, dict)):
        return [] if recorded == settings else [prefix]
    if not prefix:
        recorded, settings = _compared_versions(recorded, settings)
    keys = sorted(set(recorded) | set(settings), key=str)
    return [d for k in keys
            for d in differences(recorded.get(k, _MISSING), settings.get(k, _MISSING),
                                 f"{prefix}{k}" if not prefix else f"{prefix}.{k}")]


def _compared_versions(a: dict, b: dict) -> tuple[dict, dict]:
    """Both records with their `versions` cut to the `COMPARED_VERSIONS` both recorded (a
    record made before a version was recorded is not refused for it)."""
    va, vb = (r.get("versions") if isinstance(r.get("versions"), dict) else {} for r in (a, b))
    both = [k for k in COMPARED_VERSIONS if k in va and k in vb]

    def cut(r: dict, v: dict) -> dict:
        out = {k: x for k, x in r.items() if k != "versions"}
        return {**out, "versions": {k: v[k] for k in both}} if both else out
    return cut(a, va), cut(b, vb)


def current(settings: dict) -> dict:
    """`settings` as a record made now holds them: with this process's `versions`."""
    from mdrlt.search.multipoint import versions
    return {**settings, "versions": versions()}


def describe(keys: list[str], recorded: dict, settings: dict) -> str:
    """The differing `keys` for a message: each with both values where they are short."""
    def value(obj, key):
        for part in key.split("."):
            obj = obj.get(part, _MISSING) if isinstance(obj, dict) else _MISSING
        return "none" if obj is _MISSING else json.dumps(obj)

    out = []
    for k in keys:
        old, new = value(recorded, k), value(settings, k)
        out.append(f"{k} ({old} there, {new} now)" if len(old) + len(new) < 40 else k)
    return ", ".join(out[:6]) + (f" and {len(out) - 6} more" if len(out) > 6 else "")


def _problem(folder: Path, settings: dict, name: str) -> tuple[str, bool] | None:
    """None if `folder` can hold a run of `settings`; else (why not, may it be emptied)."""
    record = folder / name
    if not folder.exists() or not any(folder.iterdir()):
        return None
    if not record.exists():
        return f"holds files but no {name}, so it is no mdrlt run directory", False
    try:
        recorded = read_record(record)
    except MdrltError as e:
        return f"{e}", True
    settings = current(settings)
    diff = differences(recorded, settings)
    return (f"holds a run with other settings: {describe(diff, recorded, settings)}", True) \
        if diff else None


def claim(runs: Mapping[Path, dict], overwrite: bool = False, name: str = SETTINGS):
    """Make each folder of `runs` a run directory of its settings (see the module docstring);
    every folder is checked before any is changed."""
    settings = {Path(d): json.loads(json.dumps(s)) for d, s in runs.items()}
    problems = {d: _problem(d, s, name) for d, s in settings.items()}
    for d, problem in problems.items():
        if problem is None:
            continue
        why, may_empty = problem
        if not (overwrite and may_empty):
            hint = "use another --out" + (", or --overwrite to start over" if may_empty else "")
            raise MdrltError(f"{d}: {why}; {hint}")
    for d, s in settings.items():
        if problems[d] is not None:
            for p in d.iterdir():
                shutil.rmtree(p) if p.is_dir() and not p.is_symlink() else p.unlink()
        d.mkdir(parents=True, exist_ok=True)
        if problems[d] is not None or not (d / name).exists():
            write_json(d / name, current(s))


#: the keys of a reproduction contour's settings record that describe its contour; the rest
#: are the same for every contour of one reproduction
CONTOUR_KEYS = ("contour", "contour_points", "closed")


def check_reproduction(out: Path, settings: dict, overwrite: bool = False, name: str = SETTINGS):
    """Refuse a reproduction into `out` whose settings (but its contour) differ from those of
    the contours `out` already holds (`out/contours/*/settings.json`), before anything there
    changes: its tables would mix both. `overwrite` lets it start over on its own contours."""
    folder = Path(out) / "contours"
    if overwrite or not folder.is_dir():
        return
    shared = {k: v for k, v in current(json.loads(json.dumps(settings))).items()
              if k not in CONTOUR_KEYS}
    for record in sorted(folder.glob(f"*/{name}")):
        try:
            recorded = {k: v for k, v in read_record(record).items() if k not in CONTOUR_KEYS}
        except MdrltError:
            continue  # a damaged record: `claim` sees to it if its contour is run again
        diff = differences(recorded, shared)
        if diff:
            raise MdrltError(f"{out}: holds a reproduction with other settings: "
                             f"{describe(diff, recorded, shared)}; use another --out, or "
                             "--overwrite to start over")


def check_search_run(run, flag: str = "--run") -> Path:
    """A finished search directory whose records hold what cutting with it reads."""
    p = Path(run)
    if not p.is_dir():
        raise MdrltError(f"{flag} {p}: {'is a file, not a' if p.exists() else 'no such'} "
                         "search run directory")
    for name, keys in SEARCH_RECORDS.items():
        if not (p / name).exists():
            raise MdrltError(f"{p}: no finished search here; run `mdrlt search` into it first")
        missing = [k for k in keys if k not in read_record(p / name)]
        if missing:
            raise MdrltError(f"{p / name}: is damaged (no {', '.join(missing)}); "
                             f"rerun `mdrlt search` into {p}")
    return p
