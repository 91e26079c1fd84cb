"""The cutting simulator: the sheet really separates, cutting equals element removal, pinch
points hold, instability is flagged."""

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from mdrlt.config import Config, SheetConfig, SimConfig
from mdrlt.contours.contour import resample_polyline
from mdrlt.sim.material import apply_membrane
from mdrlt.sim.scene import scene_xml
from mdrlt.sim.simulator import CuttingSim

SMALL = Config(sheet=SheetConfig(vertices=(13, 13)))


def cut_path(sim, path_mm, step_mm=1.0):
    prev = None
    for p in resample_polyline(np.asarray(path_mm, float), step_mm):
        prev = sim.cut_at(p, prev)
        sim.step()


def test_uncut_sheet_is_one_piece_and_sags():
    sim = CuttingSim(SMALL)
    sim.settle()
    assert sim.pieces() == 1
    assert -sim.vertex_positions_mm()[:, 2].min() > 2.0  # gravity sag of a few mm


def test_straight_cut_separates_and_gap_opens():
    sim = CuttingSim(SMALL)
    sim.settle()
    cut_path(sim, [[50.5, 100], [50.5, 0]])
    assert sim.pieces() == 2
    sim.settle(1.0)
    x, rest = sim.vertex_positions_mm(), sim.mesh.rest_mm
    row = np.abs(rest[:, 1] - 50) < 5
    left = x[row & (rest[:, 0] < 50), 0].max()
    right = x[row & (rest[:, 0] > 51), 0].min()
    spacing = 100 / 12
    # the kerf removed one column of triangles; the sides drift further apart under gravity
    assert right - left > spacing + 1.0
    assert not sim.unstable


def test_closed_contour_cut_all_round_falls_out():
    sim = CuttingSim(SMALL)
    sim.grasp([50, 50])  # held inside, the flap cannot droop away from the blade (SFP)
    sim.settle()
    square = [[30, 30], [70, 30], [70, 70], [30, 70], [30, 30]]
    cut_path(sim, square)
    assert sim.pieces() == 2
    sim.release()
    sim.settle(1.0)
    x, rest = sim.vertex_positions_mm(), sim.mesh.rest_mm
    inside = (np.abs(rest[:, 0] - 50) < 10) & (np.abs(rest[:, 1] - 50) < 10)
    assert x[inside, 2].max() < -30  # the freed piece falls away


def test_cut_elements_vanish_from_rendering():
    sim = CuttingSim(SMALL)
    cut_path(sim, [[50.5, 100], [50.5, 0]])
    cut = ~sim.cut.intact
    transparent = sim.model.mat_rgba[sim.model.flex_matid[cut], 3]
    assert cut.sum() > 0 and np.all(transparent == 0)
    assert np.all(sim.model.mat_rgba[sim.model.flex_matid[~cut], 3] > 0)


@pytest.mark.parametrize("material", ["woven", "isotropic"])
def test_zeroed_stiffness_matches_recompiled_mesh(material):
    """The run-time cut (zeroed stiffness) equals removing the elements and recompiling."""
    cfg = Config(sheet=SheetConfig(vertices=(9, 9), material=material))
    sim = CuttingSim(cfg)
    cut_path(sim, [[40.0, 100], [40.0, 0]])
    removed = np.flatnonzero(~sim.cut.intact)
    assert 0 < len(removed) < sim.mesh.n_elem

    spec = mujoco.MjSpec.from_string(scene_xml(cfg.sheet, cfg.sim))
    elem = np.array(list(spec.flexes[0].elem)).reshape(-1, 3)
    spec.flexes[0].elem = elem[np.setdiff1d(np.arange(len(elem)), removed)].ravel().tolist()
    ref = spec.compile()
    if material != "isotropic":  # as compile_scene does: the membrane law of the elements left
        apply_membrane(ref, cfg.sheet)
    ref.dof_damping[:] = sim.model.dof_damping
    ref_data = mujoco.MjData(ref)

    sim.reset()
    sim.cut.remove(removed)
    for _ in range(150):
        sim.step()
        mujoco.mj_step(ref, ref_data)
    a = sim.vertex_positions_mm() / 1000
    b = ref_data.flexvert_xpos[:sim.mesh.n_vert]
    assert np.abs(a - b).max() < 1e-9
    assert np.abs(a[:, 2]).max() > 1e-3  # and the sheet did move


@pytest.mark.parametrize("pinch", ["servo", "weld"])
def test_grasp_holds_and_follows_the_gripper(pinch):
    sim = CuttingSim(replace(SMALL, sim=SimConfig(pinch=pinch, timestep_s=0.002)))
    v = sim.grasp([50, 50])
    sim.settle(0.3)
    sim.move_gripper([55, 50, 0])
    sim.settle(0.5)
    assert np.linalg.norm(sim.vertex_positions_mm()[v] - [55, 50, 0]) < 0.1


def test_servo_and_weld_agree():
    out = {}
    for pinch in ("servo", "weld"):
        sim = CuttingSim(replace(SMALL, sim=SimConfig(pinch=pinch, timestep_s=0.002)))
        sim.pin([30, 50])
        sim.grasp([70, 50])
        sim.settle(0.3)
        sim.move_gripper([74, 52, 0])
        sim.settle(0.5)
        out[pinch] = sim.vertex_positions_mm()
    assert np.abs(out["servo"] - out["weld"]).max() < 0.1


def test_grasp_and_release_do_not_jolt_the_sheet():
    sim = CuttingSim(SMALL)
    sim.settle(1.5)
    before = sim.vertex_positions_mm().copy()
    sim.grasp([50, 50])
    sim.step(20)
    sim.release()
    sim.grasp([30, 60])
    sim.step(20)
    assert np.abs(sim.vertex_positions_mm() - before).max() < 0.1
    assert np.abs(sim.data.qvel).max() < 0.01  # m/s


def test_instability_is_flagged_not_raised():
    sim = CuttingSim(SMALL)
    sim.data.qvel[:] = 1e12
    sim.step(3)
    assert sim.unstable


def _material_under_reference(cut, xpos, blade, reach):
    """Brute force: every usable triangle containing the blade in plan view, the top-most one
    within reach, its rest point (barycentric coordinates by a 2 x 2 solve)."""
    ok = cut.intact | (cut.cut_at >= cut.clock - cut.recent_steps)
    best = None
    for e in np.flatnonzero(ok):
        tri = xpos[cut.mesh.elem[e]]
        a = np.column_stack([tri[1, :2] - tri[0, :2], tri[2, :2] - tri[0, :2]])
        if abs(np.linalg.det(a)) < 1e-14:
            continue
        l12 = np.linalg.solve(a, blade[:2] - tri[0, :2])
        lam = np.r_[1 - l12.sum(), l12]
        z = lam @ tri[:, 2]
        if lam.min() >= -1e-9 and z >= blade[2] - reach and (best is None or z > best[0]):
            best = (z, lam @ cut.mesh.rest_mm[cut.mesh.elem[e]])
    return None if best is None else best[1]


def test_material_under_the_blade_is_the_top_most_triangle():
    sim = CuttingSim(SMALL)
    sim.settle()
    cut, rng = sim.cut, np.random.default_rng(0)
    x = sim.vertex_positions_mm() / 1000.0
    folded = x.copy()  # the right half folded over the left, 5 mm above it
    right = sim.mesh.rest_mm[:, 0] > 50
    folded[right, 0] = 0.1 - folded[right, 0]
    folded[right, 2] += 0.005
    cut.remove(np.arange(0, sim.mesh.n_elem, 7))  # some triangles cut (not counted)
    for xpos in (x, folded, x + rng.normal(0, 5e-4, x.shape)):
        hits = 0
        for blade_mm in rng.uniform(-10, 110, (60, 2)):
            blade = np.r_[blade_mm / 1000.0, 0.0]
            got = cut.material_under(xpos, blade, 0.02)
            want = _material_under_reference(cut, xpos, blade, 0.02)
            assert (got is None) == (want is None)
            if want is not None:
                hits += 1
                np.testing.assert_allclose(got, want, atol=1e-9)
        assert hits > 20
    # on the fold the upper (right) half is what the blade meets
    got = cut.material_under(folded, np.array([0.03, 0.05, 0.0]), 0.02)
    assert got is not None and got[0] > 50
