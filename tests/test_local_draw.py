"""The multi-point local draw: candidates lie within d of their own segment, a wider d reaches
farther pinch points, another draw seed draws other candidates (SDRLT's stay), and a profile
that changes only the local draw reuses every single-point method's work, never the
multi-point searches'."""

import json
from dataclasses import replace

import numpy as np
import pytest
import shapely

from mdrlt import experiments
from mdrlt.config import Config
from mdrlt.contours import load_contour, split_segments
from mdrlt.registry import CANDIDATES_IGNORE, IGNORES, LOCAL_DRAW, PROFILES
from mdrlt.search.candidates import local_candidates
from mdrlt.search.jobs import nominal
from mdrlt.sim.simulator import CuttingSim
from tests.test_stroke_paths import PROFILE, reproduce_reusing


@pytest.fixture(scope="module")
def mesh():
    return CuttingSim(nominal(Config())).mesh


def _distances(contour, mesh, d_mm: float, m: int) -> list[float]:
    """Each stroke's drawn candidates' distances (mm) to their own segment."""
    out = []
    for k, seg in enumerate(split_segments(contour)):
        drawn, _ = local_candidates(contour, seg.points, mesh, d_mm, m,
                                    np.random.default_rng(k))
        line = shapely.LineString(seg.points)
        out += [line.distance(shapely.Point(mesh.rest_mm[v])) for v in drawn]
    return out


def test_a_wider_radius_draws_farther_candidates_and_none_beyond_it(mesh):
    c = load_contour("H")
    seed, wide = _distances(c, mesh, 20.0, 20), _distances(c, mesh, 35.0, 34)
    assert max(seed) < 20.0 and max(wide) < 35.0
    assert sum(d >= 20.0 for d in wide) >= 5  # the band 20-35 mm is drawn from
    assert len(wide) > len(seed)


def test_the_wide_profile_changes_only_the_local_draw():
    wide, base = PROFILES["wide"], PROFILES["pathstart"]
    assert (wide.d_frac, wide.m_two, wide.m_more) == (0.35, 34, 17)
    assert replace(wide, d_frac=base.d_frac, m_two=base.m_two, m_more=base.m_more) == base


def test_only_the_single_point_methods_ignore_the_local_draw():
    for key in LOCAL_DRAW:
        assert all(key in IGNORES[m] for m in ("ntb", "sfp", "stp", "sdrlt"))
        assert not any(key in IGNORES[m] or key in CANDIDATES_IGNORE[m]
                       for m in ("mdrlt1", "mdrlt2"))


def test_reproduce_reuses_the_single_point_methods_and_draws_the_multi_point_ones_again(
        tmp_path, monkeypatch):
    old, new, res = reproduce_reusing(tmp_path, monkeypatch, PROFILE,
                                      replace(PROFILE, d_frac=0.35, m_two=3),
                                      ("sfp", "sdrlt", "mdrlt1"))
    assert res["sfp"]["reused_from"] == res["sdrlt"]["reused_from"] == str(old)
    assert "reused_from" not in res["mdrlt1"] and "candidates_from" not in res["mdrlt1"]
    drawn = [json.loads((experiments.search_path(run, "H", "mdrlt1") / "manifest.json")
                        .read_text())["drawn"] for run in (old, new)]
    assert [len(s) for s in drawn[0]] == [2, 2] and [len(s) for s in drawn[1]] == [3, 3]


def test_another_draw_seed_draws_other_local_candidates_and_the_same_sdrlt_ones():
    from mdrlt.search.multipoint import plan_search
    c, config = load_contour("H"), Config()
    base, other = PROFILES["pathstart"], PROFILES["draw1"]
    assert replace(other, draw_seed=0) == base
    for variant in ("sdrlt", "mdrlt1"):
        a, b = (plan_search(c, variant, p, 0, config)["drawn"] for p in (base, other))
        assert (a == b) == (variant == "sdrlt")
        assert [len(s) for s in a] == [len(s) for s in b]  # as many, within the same radius
    assert plan_search(c, "mdrlt1", base, 0, config)["drawn"] == plan_search(
        c, "mdrlt1", replace(base, draw_seed=0), 0, config)["drawn"]


def test_a_negative_draw_seed_is_refused():
    with pytest.raises(ValueError, match="draw_seed -1"):
        replace(PROFILES["pathstart"], draw_seed=-1)
