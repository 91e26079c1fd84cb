"""The membrane law: MuJoCo's own isotropic stiffness reproduced, and moduli measured on the
simulated sheet (uniaxial warp / weft stretch, picture-frame shear) match the configured ones."""

import copy

import numpy as np
import pytest

from mdrlt.config import SheetConfig, SimConfig
from mdrlt.sim.material import Moduli, apply_membrane, measure
from mdrlt.sim.scene import compile_scene

WOVEN = SheetConfig(vertices=(13, 13), material="woven", weft_to_warp=0.7, shear_to_warp=0.05)
ISOTROPIC = SheetConfig(vertices=(13, 13), material="isotropic")


def test_isotropic_law_reproduces_mujocos_compiled_stiffness():
    model = copy.copy(compile_scene(ISOTROPIC, SimConfig()))
    compiled = model.flex_stiffness.copy()
    apply_membrane(model, ISOTROPIC)
    np.testing.assert_allclose(model.flex_stiffness, compiled, rtol=1e-9, atol=1e-6)


@pytest.mark.parametrize("sheet", [ISOTROPIC, WOVEN], ids=["isotropic", "woven"])
def test_measured_moduli_match_configured(sheet):
    out = measure(sheet)
    for key in ("warp", "weft", "shear"):
        assert out["ratio"][key] == pytest.approx(1.0, rel=0.15), (key, out)
    assert out["shear_interior_residual_n"] < 1e-9


def test_woven_shear_is_the_configured_fraction_of_warp():
    m = measure(WOVEN)["measured"]
    assert m["shear_pa"] / m["warp_pa"] == pytest.approx(WOVEN.shear_to_warp, rel=0.15)
    iso = measure(ISOTROPIC)["measured"]
    assert iso["shear_pa"] / iso["warp_pa"] == pytest.approx(1 / (2 * 1.3), rel=0.15)


def test_bad_moduli_are_refused():
    with pytest.raises(ValueError, match="positive"):
        Moduli(1e5, 1e5, 0.0, 0.3).plane_stress()
    with pytest.raises(ValueError, match="Poisson"):
        Moduli(1e4, 1e5, 1e3, 0.5).plane_stress()


def test_changing_the_material_invalidates_cached_orders(tmp_path, monkeypatch):
    from mdrlt.config import Config
    from mdrlt.contours import get_testbed
    from mdrlt.methods import choose_order

    monkeypatch.setenv("MDRLT_CACHE", str(tmp_path))
    contour = get_testbed()["H"]
    tiny = Config().with_sheet(vertices=(9, 9), material="isotropic")
    choose_order(contour, tiny)
    choose_order(contour, tiny)  # a hit: no new entry
    assert len(list(tmp_path.rglob("*.json"))) == 1
    choose_order(contour, tiny.with_sheet(material="woven"))
    assert len(list(tmp_path.rglob("*.json"))) == 2


def test_open_cut_deviates_more_on_woven_gauze_and_a_pinch_helps():
    """Low shear lets the material ahead of the blade move: an open cut (testbed H) strays
    further under NTB than on the isotropic sheet of the same tensile stiffness, and holding a
    good pinch point (SFP) brings it back."""
    from mdrlt.config import Config
    from mdrlt.contours import get_testbed, split_segments
    from mdrlt.episode import CutPlan, Episode
    from mdrlt.methods import select_pinch
    from mdrlt.policies import hold_still

    h = get_testbed()["H"]
    plan = CutPlan(tuple(range(len(split_segments(h)))), False)
    ntb = {}
    for mat in ("isotropic", "woven"):
        cfg = Config().with_sheet(vertices=(13, 13), material=mat).nominal()
        ntb[mat] = Episode(h, plan, cfg).run().symmetric_difference_mm2
    assert ntb["woven"] > 1.5 * ntb["isotropic"]
    woven = Config().with_sheet(vertices=(13, 13), material="woven").nominal()
    _, scored = select_pinch(h, plan, hold_still, woven, 4, 0)
    assert min(s for _, s in scored) < 0.8 * ntb["woven"]
