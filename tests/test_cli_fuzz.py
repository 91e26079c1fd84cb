"""Fuzzing the command line (issue 14): seeded, generated bad contour files (JSON and Berkeley
.npz) and argument combinations of every subcommand, each run as its own `mdrlt` process.
Every case must end with exit 0 or 2 within TIMEOUT_S, with no traceback and at most one line
on stderr, and no case aimed at an existing run directory with other settings may change it.

Cases are cheap by construction: one that might pass every check carries a "poison" (an
output path that cannot be written, checked last before any work starts), or it is cheap
when it passes (`contours show --no-order`, `contours list`, `--help`). The default suite
runs DEFAULT_CASES cases; the `slow` one SLOW_CASES more with another seed. MDRLT_FUZZ_CASES
and MDRLT_FUZZ_SEED pick another size or seed for the default one.
"""

from __future__ import annotations

import hashlib
import io
import json
import math
import os
import random
import re
import signal
import subprocess
import sys
import time
import zipfile
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np
import pytest

from mdrlt.cli import RANGES, build_parser
from mdrlt.registry import DEFAULT_PROFILE, PROFILES

SEED = int(os.environ.get("MDRLT_FUZZ_SEED", 14))
DEFAULT_CASES = int(os.environ.get("MDRLT_FUZZ_CASES", 100))
SLOW_CASES = 500
TIMEOUT_S = 60  #: per case: a case that runs longer hangs
POOL = 2
ROOT = os.geteuid() == 0  # root reads unreadable files and writes in read-only folders
#: the existing run directory's settings (aimed at with other ones)
RUN_ARGV = ["reproduce", "--contours", "H", "--methods", "ntb", "--trials", "1", "--json"]
RUN_SETTINGS = dict(trials=1, seed=0, profile=DEFAULT_PROFILE)


@dataclass
class Case:
    kind: str
    argv: list  # str or bytes (undecodable file names)
    aims_at_run: bool = False
    result: dict = field(default_factory=dict)


# ------------------------------------------------------------------ contour files
def closed_points(rng) -> list:
    """A simple, star-shaped polygon inside the sheet, its first point repeated at the end."""
    n, cx, cy, r = rng.randint(3, 24), rng.uniform(30, 70), rng.uniform(30, 70), rng.uniform(5, 25)
    angles = sorted({round(rng.uniform(0, 2 * math.pi), 4) for _ in range(n)})
    while len(angles) < 3:
        angles = sorted({*angles, round(rng.uniform(0, 2 * math.pi), 4)})
    pts = [[round(cx + r * rng.uniform(0.4, 1) * math.cos(a), 3),
            round(cy + r * rng.uniform(0.4, 1) * math.sin(a), 3)] for a in angles]
    return pts + [list(pts[0])]


def open_points(rng) -> list:
    """An x-monotone polyline from the left edge to the right one (maybe turned on its side)."""
    xs = sorted({round(rng.uniform(1, 99), 3) for _ in range(rng.randint(0, 10))})
    pts = [[0.0, rng.uniform(5, 95)]] + [[x, rng.uniform(5, 95)] for x in xs] + \
        [[100.0, rng.uniform(5, 95)]]
    pts = [[round(x, 3), round(y, 3)] for x, y in pts]
    return [[y, x] for x, y in pts] if rng.random() < 0.3 else pts


def valid_contour(rng) -> dict:
    closed = rng.random() < 0.5
    return {"closed": closed, "points": closed_points(rng) if closed else open_points(rng)}


def _mutate_point(rng, c):
    k = rng.randrange(len(c["points"]))
    c["points"][k] = rng.choice([[1], [1, 2, 3], ["1", "2"], [True, False], None, [[1, 2]], {},
                                 [1, None], "1,2", [], 5])
    return c


def _set_coordinate(rng, c, value):
    k, i = rng.randrange(len(c["points"])), rng.randrange(2)
    c["points"][k][i] = value
    return c


def _raw_coordinate(rng, c, text: str) -> str:
    """The JSON text with one coordinate written as `text` (numbers json cannot make)."""
    marker = 123456.789
    return json.dumps(_set_coordinate(rng, c, marker)).replace(str(marker), text, 1)


def _few(rng, c):
    c["points"] = c["points"][:rng.choice([0, 1, 2])]
    if c["closed"] and c["points"]:
        c["points"].append(list(c["points"][0]))
    return c


def _duplicate(rng, c):
    pts, how = c["points"], rng.choice(["consecutive", "all", "touch"])
    k = rng.randrange(len(pts) - 1)
    if how == "consecutive":
        pts[k + 1:k + 1] = [list(pts[k]) for _ in range(rng.randint(1, 4))]
    elif how == "all":
        c["points"] = [list(pts[0]) for _ in pts]
    elif len(pts) > 3:  # a later vertex on an earlier one
        pts[-2 if c["closed"] else -1] = list(pts[1])
    return c


def _intersect(rng, c):
    pts = c["points"]
    if c["closed"] and len(pts) > 4:
        i, j = sorted(rng.sample(range(len(pts) - 1), 2))
        pts[i], pts[j] = pts[j], pts[i]
        pts[-1] = list(pts[0])
    else:  # a bow tie
        c.update(closed=True, points=[[20, 20], [80, 80], [80, 20], [20, 80], [20, 20]])
    return c


def _wrong_keys(rng, c):
    how = rng.choice(["drop closed", "drop points", "rename", "empty object"])
    if how == "drop closed":
        del c["closed"]
    elif how == "drop points":
        del c["points"]
    elif how == "rename":
        c = {rng.choice(["Points", "point", "pts", " points"]): c["points"], "closed": c["closed"]}
    else:
        c = {}
    return c


def _degenerate(rng, c):
    return rng.choice([
        {"closed": False, "points": [[0, 0], [50, 0], [100, 0]]},  # along the border
        {"closed": False, "points": [[0, 50], [100, 50], [0, 50.000001]]},  # back on itself
        {"closed": True, "points": [[10, 10], [20, 10], [30, 10], [10, 10]]},  # no area
        {"closed": True, "points": [[50, 50], [50 + 1e-9, 50], [50, 50 + 1e-9], [50, 50]]},
        {"closed": True, "points": [[0, 0], [100, 0], [100, 100], [0, 100], [0, 0]]},  # the sheet
        {"closed": False, "points": [[0, 0], [100, 100]]},  # corner to corner
        {"closed": False, "points": [[2, 50], [98, 50]]},  # ends inside the tolerance
        {"closed": False, "points": [[50, 50], [100, 50]]},  # starts inside the sheet
        {"closed": True, "points": [[1e-320, 50], [50, 1e-320], [50, 50], [1e-320, 50]]},
    ])


def _many(rng, c):
    n = rng.choice([2_000, 20_000])
    x = np.linspace(0, 100, n)
    y = 50 + 10 * np.sin(x * rng.uniform(0.1, 3))
    return {"closed": False, "points": np.round(np.column_stack([x, y]), 4).tolist()}


def _names(rng, c):
    c["name"] = rng.choice([123, None, [], True, "", " ", ".", "..", "../../escaped", "a/b",
                            "a\\b", "\n", "tab\tname", "\ud800", "\x00", "x" * 5000, "名前",
                            "H", "ok-name_1"])
    return c


def _deep(rng, c):
    d = rng.choice([50, 5000, 200_000])
    return '{"closed": false, "points": ' + "[" * d + "]" * d + "}"


JSON_BAD = {  # name -> (rng, a valid contour dict) -> dict or text or bytes
    "valid": lambda rng, c: c,
    "truncated": lambda rng, c: (t := json.dumps(c))[:rng.randrange(len(t))],
    "closed not a bool": lambda rng, c: {**c, "closed": rng.choice(
        ["yes", 1, 0, None, [], {}, "true", 1.0])},
    "points not a list": lambda rng, c: {**c, "points": rng.choice(
        ["", "0,0;1,1", 5, None, {"x": [1]}, [1, 2, 3, 4], [[[1, 2]]], True])},
    "a bad point": _mutate_point,
    "NaN or infinity": lambda rng, c: _set_coordinate(rng, c, rng.choice(
        [math.nan, math.inf, -math.inf])),
    "overflowing number": lambda rng, c: _raw_coordinate(rng, c, rng.choice(
        ["1e999", "-1e999", "9" * 400, "-" + "9" * 400, "9" * 5000, "1" + "0" * 4400])),
    "huge or negative": lambda rng, c: _set_coordinate(rng, c, rng.choice(
        [1e300, -1e300, 1e20, -50, -1e-3, 100.000001, 2**63, -(2**63), 1e-320, -0.0])),
    "too few points": _few,
    "duplicated points": _duplicate,
    "self-intersecting": _intersect,
    "wrong keys": _wrong_keys,
    "degenerate": _degenerate,
    "many points": _many,
    "odd names": _names,
    "deeply nested": _deep,
    "not an object": lambda rng, c: rng.choice([[c], "contour", 3, None, True, []]),
    "binary garbage": lambda rng, c: bytes(rng.randrange(256) for _ in range(rng.randint(1, 600))),
    "not UTF-8": lambda rng, c: rng.choice([json.dumps(c).encode("utf-16"),
                                            b"\xff\xfe\x00garbage", b'{"closed": \xe9}',
                                            "\ufeff".encode() + json.dumps(c).encode()]),
    "empty": lambda rng, c: rng.choice(["", " ", "\n\n", "null", "{}"]),
}


def npz_bytes(**arrays) -> bytes:
    buf = io.BytesIO()
    np.savez(buf, **arrays)
    return buf.getvalue()


def _grid(rng, closed=None) -> np.ndarray:
    c = valid_contour(rng) if closed is None else \
        {"closed": closed, "points": closed_points(rng) if closed else open_points(rng)}
    return np.round(np.array(c["points"]) * 49 / 100).astype(int)


def _npz_points(rng, pts):
    return npz_bytes(points=pts, corners=np.zeros((4, 2)))


def _npz_header_lies(rng):
    """A zip whose points.npy claims a shape its data does not hold."""
    shape = rng.choice(["(1000000, 3)", "(4611686018427387904, 3)", "(-1, 3)", "(3,"])
    header = "{'descr': '<f8', 'fortran_order': False, 'shape': %s, }" % shape
    npy = b"\x93NUMPY\x01\x00" + len(header).to_bytes(2, "little") + header.encode() + b"\0" * 48
    buf = io.BytesIO()
    with zipfile.ZipFile(buf, "w") as z:
        z.writestr("points.npy", npy)
    return buf.getvalue()


def _npz_corrupt(rng):
    data = bytearray(npz_bytes(points=_grid(rng).astype(float)))
    for _ in range(rng.randint(1, 20)):
        data[rng.randrange(4, len(data))] = rng.randrange(256)
    return bytes(data)


NPZ_BAD = {  # name -> rng -> bytes
    "valid": lambda rng: _npz_points(rng, _grid(rng)),
    "valid K x 2 floats": lambda rng: _npz_points(rng, _grid(rng)[:, :2].astype(float)),
    "K x 3 grid": lambda rng: _npz_points(rng, np.column_stack(
        [g := _grid(rng, closed=True), np.zeros(len(g), int)])),
    "no points": lambda rng: rng.choice([npz_bytes(corners=np.zeros((4, 2))), npz_bytes(),
                                         npz_bytes(Points=_grid(rng))]),
    "wrong shape": lambda rng: _npz_points(rng, rng.choice([
        np.arange(6.0), np.zeros((5, 4)), np.zeros((5, 3, 1)), np.array(3.0), np.zeros((0, 3)),
        np.zeros((0, 2)), np.zeros((1, 2)), np.zeros((5, 1))])),
    "wrong dtype": lambda rng: _npz_points(rng, rng.choice([
        np.array([["a", "b"], ["c", "d"]]), np.ones((3, 2), bool), np.ones((3, 2), complex),
        np.array([[1, 2], [3]], dtype=object), np.zeros((3, 2), "datetime64[s]"),
        np.zeros(3, dtype=[("x", float), ("y", float)])])),
    "NaN or infinity": lambda rng: _npz_points(rng, np.where(
        np.arange(len(g := _grid(rng).astype(float)))[:, None] == 1,
        rng.choice([np.nan, np.inf, -np.inf]), g)),
    "huge or negative": lambda rng: _npz_points(rng, np.where(
        np.arange(len(g := _grid(rng).astype(float)))[:, None] == 1,
        rng.choice([1e308, -1e308, -1, 50, 1e20]), g)),
    "huge integers": lambda rng: _npz_points(rng, np.full((4, 2), np.iinfo(np.uint64).max)),
    "duplicated points": lambda rng: _npz_points(rng, np.repeat(_grid(rng), 2, axis=0)),
    "self-intersecting": lambda rng: _npz_points(rng, np.array(
        [[10, 10], [40, 40], [40, 10], [10, 40], [10, 10]])),
    "truncated": lambda rng: (d := npz_bytes(points=_grid(rng)))[:rng.randrange(len(d))],
    "corrupt": _npz_corrupt,
    "header lies": _npz_header_lies,
    "binary garbage": lambda rng: rng.choice([b"", b"PK\x03\x04", b"PK\x03\x04" + bytes(
        rng.randrange(256) for _ in range(300)), bytes(rng.randrange(256) for _ in range(300))]),
    "an .npy file": lambda rng: (np.save(buf := io.BytesIO(), _grid(rng)), buf.getvalue())[1],
}

SPECIAL = ("a folder", "a FIFO", "a symlink loop", "a dangling link", "a device", "unreadable",
           "under a file")


class Files:
    """Writes the generated files under `root`, each with a new name."""

    def __init__(self, root: Path):
        self.root, self.n = root, 0
        root.mkdir(parents=True, exist_ok=True)
        self.a_file = self.write("plain.txt", b"not a folder")
        self.dangling, self.loop = root / "dangling", root / "loop"
        os.symlink("gone", self.dangling)
        os.symlink("loop", self.loop)

    def name(self, stem: str) -> Path:
        self.n += 1
        return self.root / f"{self.n:04d}_{re.sub('[^a-z0-9]+', '-', stem.lower())}"

    def write(self, name: str, data) -> Path:
        p = self.root / name
        p.write_bytes(data.encode("utf-8", "surrogatepass") if isinstance(data, str) else data)
        return p

    def contour(self, rng) -> tuple[str, Path]:
        """(what it is, its path): a generated contour file or something where one is meant."""
        suffix = rng.choice([".json"] * 6 + [".npz"] * 3 + [".JSON", ".txt", ""])
        if rng.random() < 0.12:
            what = rng.choice(SPECIAL)
            return what, self.special(what, self.name(what).with_suffix(suffix or ".json"))
        if suffix.lower() == ".npz":
            what = rng.choice(list(NPZ_BAD))
            data = NPZ_BAD[what](rng)
            p = self.name(what).with_suffix(suffix)
            if rng.random() < 0.05:  # stem "..": a name that is a path
                p = p.with_name("...npz")
                if p.exists():
                    p = self.name("dots").with_suffix(".npz")
            return f"npz {what}", self.write(p.name, data)
        what = rng.choice(list(JSON_BAD))
        data = JSON_BAD[what](rng, valid_contour(rng))
        if not isinstance(data, (str, bytes)):
            data = json.dumps(data)
        return f"json {what}", self.write(self.name(what).with_suffix(suffix).name, data)

    def special(self, what: str, p: Path) -> Path:
        if what == "a folder":
            p.mkdir()
        elif what == "a FIFO":  # reading it would wait for ever
            os.mkfifo(p)
        elif what == "a symlink loop":
            os.symlink(p.name, p)
        elif what == "a dangling link":
            os.symlink(p.name + ".gone", p)
        elif what == "a device":
            os.symlink("/dev/zero", p)
        elif what == "unreadable":
            p.write_text(json.dumps({"closed": False, "points": [[0, 50], [100, 50]]}))
            p.chmod(0)
        else:
            p = self.a_file / p.name
        return p

    def folder(self, rng) -> Path:
        """A folder of contour files (reproduce --contours DIR)."""
        d = self.name("folder")
        d.mkdir()
        for _ in range(rng.randint(0, 3)):
            what, p = self.contour(rng)
            if p.parent == self.root and not p.is_symlink() and p.is_file():
                os.link(p, d / p.name)
        return d


# ------------------------------------------------------------------ arguments
INTS = ["-1", "0", "1", "2", "-0", "4294967295", "4294967296", "1e3", "1.5", "abc", "", "nan",
        "0x10", "1_0", "\u0663", " 7", "+3", "-" + "9" * 25, "9" * 25, "9" * 5000, "--1"]
FLOATS = ["nan", "inf", "-inf", "0", "-0", "1e-320", "1e308", "1e309", "-1", "0.5", "1", "abc",
          "", "1e", "0x1p3", "1_0.5", "NaN", "\u221e", "-1e-9", "0.999999"]
SIZES = ["0x0", "-16x16", "axb", "99999x480", "640", "", "640x480x3", "15x15", "17x16",
         "1e3x2", "nanxnan", "16 x 16", "x", "4294967296x16"]
STRINGS = ["", " ", "-", "x" * 3000, "localhost:0", "ray://", "\n", "auto", "256.256.256.256:1"]
LONG_NAME = "a" * 300
LONG_PATH = "a/" * 2100 + "x"


def bad_out_files(files: Files, suffix: str) -> list:
    """Output files that cannot be written."""
    out = [str(files.root / "missing" / f"x{suffix}"), str(files.root), str(files.a_file / "x"),
           "/proc/fuzz" + suffix, LONG_NAME + suffix, LONG_PATH + suffix, "",
           os.fsencode(files.root / "missing") + b"/\xff" + suffix.encode()]
    if not ROOT:
        out.append(str(files.read_only / f"x{suffix}"))
    return out


def bad_out_dirs(files: Files) -> list:
    out = [str(files.a_file), str(files.a_file / "sub"), "/proc/fuzz", LONG_NAME, LONG_PATH,
           os.fsencode(files.a_file) + b"/\xff", str(files.dangling), str(files.dangling / "sub"),
           str(files.loop)]
    if not ROOT:
        out.append(str(files.read_only / "sub"))
    return out


def contour_specs(files: Files, rng) -> list:
    """A contour argument: a testbed name, an odd word, or a generated file."""
    r = rng.random()
    if r < 0.25:
        return rng.choice(["A", "h", " N ", "testbed", "ZZ", "", "-", ".", "..", "/",
                           LONG_NAME, LONG_PATH, "H.json", "a" * 300 + ".json",
                           os.fsencode(files.root) + b"/\xff.json", "\u0391"])
    return str(files.contour(rng)[1])


def option_values(action, files: Files, rng, cmd: str) -> list:
    """One option's arguments (a list: nargs), drawn from good and bad values."""
    n = action.nargs
    count = 2 if n == 2 else rng.randint(0, 3) if n == "+" else 1
    if action.choices:
        pool = list(action.choices) + ["", "NTB", "magic", f"{list(action.choices)[0]} ",
                                       ",".join(list(action.choices)[:2])]
    elif action.type is int:
        pool = INTS
    elif action.type is float:
        pool = FLOATS + ["60", "50", "-5", "101"]
    elif action.dest == "size":
        pool = SIZES
    elif action.dest == "run":
        fake = files.root / "fake_search"
        pool = [str(files.root / "missing"), str(files.a_file), str(files.root / "empty"),
                str(fake), LONG_NAME, os.fsencode(files.root) + b"\xff"]
    elif action.dest == "png":
        n_png = rng.randrange(10**6)
        pool = [str(files.root / f"p{n_png}.png"), str(files.root / f"p{n_png}"),
                str(files.root / "x.jpg"), "b" * 252, *bad_out_files(files, ".png")]
        if rng.random() < 0.6:  # drawing costs a second or two: mostly bad ones
            pool = pool[2:]
    elif action.dest == "contours":
        return [contour_specs(files, rng) if rng.random() < 0.8 else str(files.folder(rng))
                for _ in range(count)] if rng.random() < 0.8 else ["testbed"]
    else:
        pool = STRINGS
    return [rng.choice(pool) for _ in range(count)]


def subcommands():
    """{'cut': parser, ..., 'contours show': parser, 'contours list': parser}."""
    top = build_parser()
    out = {}
    for name, sp in _sub(top).choices.items():
        if any(isinstance(a, type(_sub(top))) for a in sp._actions):
            out.update({f"{name} {n}": p for n, p in _sub(sp).choices.items()})
        else:
            out[name] = sp
    return out


def _sub(parser):
    return next(a for a in parser._actions if a.__class__.__name__ == "_SubParsersAction")


#: what each subcommand checks last before any work starts (always bad in a case that could
#: pass every check): the option and what makes it bad
POISON = {"cut": "--video", "render": "--out", "train": "--out", "search": "--out",
          "reproduce": "--out", "contours show": "--no-order"}


def poison(cmd: str, files: Files, rng) -> list:
    opt = POISON.get(cmd)
    if opt == "--no-order":
        return [opt]
    if opt == "--video" or cmd == "render":
        return [opt, rng.choice(bad_out_files(files, ".mp4"))]
    return [opt, rng.choice(bad_out_dirs(files))] if opt else []


def options(parser) -> list:
    return [a for a in parser._actions if a.option_strings and a.dest not in ("help", "version")]


def positional(cmd: str, files: Files, rng) -> list:
    return [contour_specs(files, rng)] if cmd in ("cut", "render", "train", "search",
                                                  "contours show") else []


def required(cmd: str, parser, files: Files, rng) -> list:
    """Good values of the required options (a case's early error does the refusing)."""
    out = []
    for a in options(parser):
        if a.required and a.option_strings[0] != POISON.get(cmd):
            out += [a.option_strings[0], *(["60", "50"] if a.nargs == 2 else ["H"])]
    if POISON.get(cmd) == "--out":
        out += ["--out", str(files.name("new_out")) + (".mp4" if cmd == "render" else "")]
    return out


def mutations(cmd, parser, files, rng, skip=()) -> list:
    """A few options with values drawn from good and bad ones (never those in `skip`)."""
    acts = [a for a in options(parser) if a.option_strings[0] not in skip]
    argv = []
    for a in rng.sample(acts, min(len(acts), rng.randint(0, 4))):
        flag = rng.choice(a.option_strings)
        if rng.random() < 0.1 and len(flag) > 4:  # argparse takes unique prefixes
            flag = flag[:rng.randint(3, len(flag) - 1)]
        argv += [flag] if a.nargs == 0 else [flag, *option_values(a, files, rng, cmd)]
    return argv


def early_error(cmd, parser, files, rng) -> tuple[list, str]:
    """Arguments that fail before any work (argparse or the numeric ranges), and the option
    they set (None if none)."""
    nums = [a for a in options(parser) if a.type in (int, float) and a.nargs is None and (
        a.dest in RANGES or a.dest == "fps")]
    how = rng.choice(["range", "range", "not a number", "choice", "unknown option",
                      "missing value", "extra positional"])
    if how == "range" and nums:
        a = rng.choice(nums)
        ok = RANGES.get(a.dest, (lambda v: 0 < v <= 240, None))[0]
        bad = [v for v in (INTS if a.type is int else FLOATS) if _converts(a.type, v) and
               not ok(a.type(v))]
        return [a.option_strings[0], rng.choice(bad)], a.option_strings[0]
    if how == "not a number" and nums:
        a = rng.choice(nums)
        return [a.option_strings[0], rng.choice(["abc", "", "1e", "--", "1,5"])], \
            a.option_strings[0]
    chosen = [a for a in options(parser) if a.choices]
    if how == "choice" and chosen:
        a = rng.choice(chosen)
        return [a.option_strings[0], rng.choice(["magic", "", "NTB", "top,both"])], \
            a.option_strings[0]
    if how == "missing value":
        a = rng.choice([a for a in options(parser) if a.nargs != 0] or options(parser))
        return [a.option_strings[0]], "end"
    if how == "extra positional":
        return ["H", "extra", "words"], None
    return [rng.choice(["--bogus", "--trial", "-x", "--out=", "---", "--json=1"]), "1"], None


def _converts(typ, v) -> bool:
    try:
        typ(v)
        return True
    except ValueError:
        return False


def arg_case(files: Files, rng) -> Case:
    """A subcommand with a few options from good and bad values, and its poison or an error
    argparse or the numeric ranges see at once."""
    cmds = subcommands()
    cmd = rng.choice(sorted(cmds))
    parser = cmds[cmd]
    head = cmd.split()
    if rng.random() < 0.5:
        tail = poison(cmd, files, rng)
        argv = head + positional(cmd, files, rng) + required(cmd, parser, files, rng) + \
            mutations(cmd, parser, files, rng, skip=(POISON.get(cmd),)) + tail
        return Case(f"{cmd}: poisoned options", argv)
    bad, opt = early_error(cmd, parser, files, rng)
    rest = mutations(cmd, parser, files, rng, skip=(opt,))
    argv = head + positional(cmd, files, rng) + required(cmd, parser, files, rng)
    argv += rest + bad if opt == "end" else bad + rest if rng.random() < 0.5 else rest + bad
    if POISON.get(cmd) == "--no-order" and "--no-order" not in argv:
        argv.append("--no-order")
    return Case(f"{cmd}: early error", argv)


def soup_case(files: Files, rng) -> Case:
    """A token soup of one subcommand's options and values, then its poison."""
    cmds = subcommands()
    cmd = rng.choice(sorted(cmds))
    parser = cmds[cmd]
    vocab = [s for a in options(parser) for s in a.option_strings
             if s != POISON.get(cmd)] + ["--", "-", "-h", "--json", "H", "1", "-1", "nan", ""]
    soup = [rng.choice(vocab) if rng.random() < 0.6 else rng.choice(INTS + FLOATS + STRINGS)
            for _ in range(rng.randint(1, 8))]
    argv = cmd.split() + soup + poison(cmd, files, rng)
    if "--" in soup and POISON.get(cmd) == "--no-order":  # after "--" it is a positional
        argv = argv[:-1] + ["--no-order"]
        argv.insert(len(cmd.split()), "--no-order")
    return Case(f"{cmd}: token soup", argv)


def contour_case(files: Files, rng) -> Case:
    """A generated contour file through a subcommand that stops right after loading it."""
    what, p = files.contour(rng)
    spec = str(p)
    how = rng.choice(["show", "show", "show text", "show png", "cut", "render", "train",
                      "search", "reproduce"])
    argv = {
        "show": ["contours", "show", spec, "--no-order", "--json"],
        "show text": ["contours", "show", spec, "--no-order"],
        "show png": ["contours", "show", spec, "--no-order", "--png",
                     str(files.name("show")) + ".png"],
        "cut": ["cut", spec, "--trials", "1", "--json", "--method", "sdrlt"],  # no --run
        "render": ["render", spec, "--method", "mdrlt1", "--out", "v.mp4"],  # no --run
        "train": ["train", spec, "--pinch", "-1", "200", "--out", "t", "--json"],  # off the sheet
        "search": ["search", spec, "--json", "--out", str(files.a_file)],
        "reproduce": ["reproduce", "--contours", spec, *(["A"] * (rng.random() < 0.3)),
                      "--json", "--out", str(files.a_file)],
    }[how]
    return Case(f"{how}: {what}", argv)


def cheap_case(files: Files, rng) -> Case:
    """Cases that pass: help, the version, the testbed."""
    cmd = rng.choice(sorted(subcommands()))
    return Case("cheap", rng.choice([
        cmd.split() + ["--help"], ["--version"], ["contours", "list"], ["contours", "list",
                                                                        "--json"], [],
        ["contours", "show", rng.choice("ABCDEFGHIJKLMN"), "--no-order",
         *(["--json"] * (rng.random() < 0.5))], ["--help", "cut"], ["help"]]))


def run_case(files: Files, rng, run: str) -> Case:
    """A case aimed at the existing run directory `run` with other settings: refused."""
    s = dict(RUN_SETTINGS)
    while s == RUN_SETTINGS:
        s = dict(trials=rng.choice([1, 2, 3]), seed=rng.choice([0, 1, 7]),
                 profile=rng.choice(list(PROFILES)))
    target = rng.choice([run, run + "/", run + "/.", str(files.root.parent / run),
                         run + "/contours/..", "./" + run])
    how = rng.choice(["reproduce", "reproduce", "reproduce", "train", "search", "outputs",
                      "cut", "contours"])
    if how == "reproduce":
        contours = rng.sample(["H", "h", "A", "N", "testbed", "names"], rng.randint(1, 2))
        contours = [str(files.contour(rng)[1]) if c == "names" else c for c in contours]
        methods = rng.sample(["ntb", "sfp", "stp", "sdrlt", "mdrlt1", "mdrlt2"], rng.randint(1, 2))
        argv = ["reproduce", "--contours", *contours, "--methods", *methods,
                "--trials", str(s["trials"]), "--seed", str(s["seed"]), "--profile", s["profile"],
                "--out", target, "--workers", "1", *(["--json"] * (rng.random() < 0.7))]
    elif how == "train":
        argv = ["train", "H", "--pinch", "60", "50", "--iterations", "1", "--batch", "20",
                "--workers", "1", "--json", "--out",
                rng.choice([target, run + "/contours", run + "/contours/H"]),
                *(["--overwrite"] * (rng.random() < 0.5))]
    elif how == "search":
        out = rng.choice([target, run + "/contours", run + "/contours/H"])
        over = rng.random() < 0.5 and not out.endswith("/H")  # there: a user's choice
        argv = ["search", "H", "--profile", "quick", "--workers", "1", "--json", "--out", out,
                *(["--overwrite"] * over)]
    elif how == "outputs":
        argv = rng.choice([["render", "H", "--out", target], ["cut", "H", "--video", target],
                           ["contours", "show", "H", "--no-order", "--png", target],
                           ["contours", "show", "H", "--no-order", "--png",
                            run + "/contours/H/ntb.json"]])
    elif how == "cut":
        argv = ["cut", "H", "--method", rng.choice(["sdrlt", "mdrlt1", "mdrlt2"]), "--run",
                rng.choice([target, run + "/contours/H"]), "--trials", "1", "--json"]
    else:  # the run directory as a folder of contours
        argv = ["reproduce", "--contours", rng.choice([target, run + "/contours/H"]),
                "--out", str(files.a_file)]
    return Case(f"run directory: {how}", argv, aims_at_run=True)


def regression_cases(files: Files, run: str) -> list[Case]:
    """One case for each bug the fuzzing found (the generated kinds hold them too)."""
    line = {"closed": False, "points": [[0, 50], [100, 50]]}

    def contour(name: str, data) -> str:
        return str(files.write(name, data if isinstance(data, (str, bytes)) else
                               json.dumps(data)))

    number = '{"closed": false, "points": [[0, 50], [%s, 50]]}'
    fixed = [
        ["cut", LONG_NAME],  # OSError (name too long) looking the contour up
        ["train", "H", "--pinch", "60", "50", "--out", LONG_PATH],  # the same for --out
        ["contours", "show", "H", "--no-order", "--png", "b" * 252],  # and for NAME + ".png"
        ["search", "H", "--json", "--out", str(files.dangling)],  # FileExistsError making it
        ["search", "H", "--json", "--out", str(files.loop)],  # the same
        ["contours", "show", contour("r_digits.json", number % ("1" + "0" * 4400)),
         "--no-order"],  # ValueError: more digits than Python converts
        ["contours", "show", contour("r_overflow.json", number % ("9" * 400)),
         "--no-order"],  # OverflowError: too large for a float
        ["contours", "show", contour("r_overflow.npz", npz_bytes(
            points=np.array([[0, 10], [1e308, 10]]))), "--no-order"],  # a RuntimeWarning
        ["contours", "show", contour("r_surrogate.json", {**line, "name": "\ud800"}),
         "--no-order"],  # UnicodeEncodeError printing the name
        ["contours", "show", contour("r_glyphs.json", {**line, "name": "\u540d\u524d"}),
         "--no-order", "--png", str(files.name("glyphs")) + ".png"],  # missing-glyph warnings
        ["contours", "show", "H", "--no-order", "--png",
         os.fsencode(files.root) + b"/\xff.png"],  # a file name that is no UTF-8, printed
        ["reproduce", "--contours", contour("r_escape.json", {**line, "name": "../../escaped"}),
         "--methods", "ntb", "--trials", "1", "--json",
         "--out", str(files.name("escape"))],  # a name that is a path: wrote outside --out
    ]
    aimed = [  # a reproduction of other settings added its contour to the run directory
        ["reproduce", "--contours", "A", "--methods", "ntb", "--trials", "1", "--seed", "7",
         "--json", "--out", run],
        ["reproduce", "--contours", contour("r_new.json", line), "--methods", "ntb", "--trials",
         "2", "--json", "--out", run]]
    return [Case("regression", a) for a in fixed] + \
        [Case("regression: run directory", a, aims_at_run=True) for a in aimed]


KINDS = [(contour_case, 9), (arg_case, 6), (soup_case, 2), (cheap_case, 1), (run_case, 3)]


def generate(root: Path, n: int, seed: int, run: str = "run") -> list[Case]:
    """n cases: the regressions, each kind once, then kinds drawn by weight."""
    rng = random.Random(seed)
    files = Files(root / "in")
    files.read_only = root / "read_only"
    files.read_only.mkdir(exist_ok=True)
    (root / "in" / "empty").mkdir(exist_ok=True)
    fake = root / "in" / "fake_search"
    fake.mkdir(exist_ok=True)
    (fake / "selection.json").write_text('{"variant": "sdrlt", "contour": "H"}')
    (fake / "manifest.json").write_text("[1, 2]")
    fixed = regression_cases(files, run)
    makers = [k for k, _ in KINDS]
    picks = makers + rng.choices(makers, [w for _, w in KINDS],
                                 k=max(0, n - len(makers) - len(fixed)))
    cases = fixed + [make(files, rng, run) if make is run_case else make(files, rng)
                     for make in picks]
    files.read_only.chmod(0o500)
    return cases


# ------------------------------------------------------------------ running
PROGRESS = re.compile(r"\d+%\|| it/s\]|s/it\]|job/s\]")


def stderr_lines(err: str) -> list[str]:
    """stderr's lines, without progress bars (tqdm redraws with carriage returns)."""
    return [ln for ln in re.split(r"[\r\n]", err) if ln.strip() and not PROGRESS.search(ln)]


def execute(case: Case, cwd: Path, env: dict) -> Case:
    t0 = time.monotonic()
    p = subprocess.Popen([sys.executable, "-m", "mdrlt.cli", *case.argv], cwd=cwd, env=env,
                         stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                         stderr=subprocess.PIPE, start_new_session=True)
    try:
        out, err = p.communicate(timeout=TIMEOUT_S)
        hang = False
    except subprocess.TimeoutExpired:
        os.killpg(p.pid, signal.SIGKILL)
        out, err = p.communicate()
        hang = True
    err = err.decode("utf-8", "backslashreplace")
    lines = stderr_lines(err)
    case.result = dict(code=p.returncode, err=err, lines=lines, hang=hang,
                       seconds=time.monotonic() - t0,
                       ok=not hang and p.returncode in (0, 2) and "Traceback" not in err and
                       len(lines) <= 1 and (p.returncode == 0 or len(lines) == 1))
    return case


def snapshot(folder: Path) -> dict:
    """Every path under `folder`: its kind, mode, size, mtime and content hash."""
    out = {}
    for p in sorted([folder, *folder.rglob("*")]):
        st = p.lstat()
        digest = hashlib.sha256(p.read_bytes()).hexdigest() if p.is_file() else None
        out[str(p.relative_to(folder))] = (st.st_mode, st.st_size, st.st_mtime_ns, digest)
    return out


def fuzz(root: Path, n: int, seed: int) -> tuple[list[Case], str, bool]:
    env = {**os.environ, "MDRLT_CACHE": str(root / "cache"),
           "MUJOCO_GL": os.environ.get("MUJOCO_GL", "egl"), "PYTHONFAULTHANDLER": "1"}
    t0 = time.monotonic()
    cases = generate(root, n, seed)
    try:
        with ThreadPoolExecutor(POOL) as pool:
            made = pool.submit(subprocess.run, [sys.executable, "-m", "mdrlt.cli", *RUN_ARGV,
                                                "--out", "run"], cwd=root, env=env,
                               capture_output=True, text=True, timeout=300)
            free = [pool.submit(execute, c, root, env) for c in cases if not c.aims_at_run]
            p = made.result()
            assert p.returncode == 0, p.stderr
            before = snapshot(root / "run")
            aimed = [pool.submit(execute, c, root, env) for c in cases if c.aims_at_run]
            for f in free + aimed:
                f.result()
        after = snapshot(root / "run")
    finally:
        (root / "read_only").chmod(0o700)
    changed = sorted(k for k in set(before) | set(after) if before.get(k) != after.get(k))
    changed += [f"{p} (outside any --out)" for p in root.rglob("escaped")]  # ../../escaped
    bad = [c for c in cases if not c.result["ok"]]
    codes = [c.result["code"] for c in cases]
    summary = (f"cli fuzz (seed {seed}): {len(cases)} cases, {len(cases) - len(bad)} pass "
               f"({codes.count(0)} exit 0, {codes.count(2)} exit 2), {len(bad)} fail, "
               f"{sum(c.result['hang'] for c in cases)} hang, "
               f"{sum(c.aims_at_run for c in cases)} aimed at a run directory "
               f"({len(changed)} paths changed), longest "
               f"{max(c.result['seconds'] for c in cases):.1f} s, "
               f"{time.monotonic() - t0:.0f} s in all")
    report = [summary] + [f"  {c.kind}: {c.argv!r:.300} -> exit {c.result['code']}"
                          f"{' (hang)' if c.result['hang'] else ''}: "
                          f"{c.result['err'][-600:]!r}" for c in bad[:20]]
    if changed:
        report.append(f"  the run directory changed: {changed[:10]}")
    return cases, "\n".join(report), bool(bad or changed)


def check(root: Path, n: int, seed: int):
    cases, report, failed = fuzz(root, n, seed)
    print(report.splitlines()[0])
    assert not failed, report


def test_cli_fuzz(tmp_path):
    """The default suite: every case exits 0 or 2 with at most one line, no hang, and the
    run directory aimed at with other settings is unchanged."""
    check(tmp_path, DEFAULT_CASES, SEED)


@pytest.mark.slow
def test_cli_fuzz_large(tmp_path):
    check(tmp_path, SLOW_CASES, SEED + 1)


def test_the_cases_are_seeded_and_cover_every_kind(tmp_path):
    def argvs(root, seed):
        return [(c.kind, [os.fsdecode(a).replace(str(root), "ROOT") for a in c.argv])
                for c in generate(root, 40, seed)]

    try:
        first, again, other = (argvs(tmp_path / d, s) for d, s in (("a", 1), ("b", 1), ("c", 2)))
    finally:
        for d in "abc":
            (tmp_path / d / "read_only").chmod(0o700)
    assert first == again and first != other
    kinds = {k.split(":")[0] for k, _ in first}
    assert {"run directory", "cheap"} <= kinds and any(k.startswith("show") for k in kinds)
