"""Behaviour of the dVRK-like PSM model (models/psm) and its Cartesian controller."""

import mujoco
import numpy as np
import pytest

from mdrlt.sim.psm import (ARM_JOINTS, DOWN, MODEL_DIR, PsmController, attach_psm, load_psm,
                           psm_path)

RCM_HEIGHT = 0.12  # RCM above the sheet plane z = 0
# 0.1 x 0.1 m square at the sheet height, 10 mm pitch, visited row by row (serpentine)
_AXIS = np.linspace(-0.05, 0.05, 11)
GRID = [(x, y, 0.0) for i, x in enumerate(_AXIS) for y in (_AXIS if i % 2 == 0 else _AXIS[::-1])]


def two_psm_scene(dt=0.002):
    """Two PSMs above a sheet at z = 0, as the cutting scene will have them."""
    spec = mujoco.MjSpec()
    spec.option.timestep = dt
    spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
    spec.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[1, 1, 0.01])
    c, s = np.cos(0.3), np.sin(0.3)
    attach_psm(spec, "psm1_", "scissor", pos=(-0.02, 0, RCM_HEIGHT), quat=(c, 0, 0, s))
    attach_psm(spec, "psm2_", "grasper", pos=(0.03, 0, RCM_HEIGHT + 0.02), quat=(0, 0, 0, 1))
    model = spec.compile()
    return model, mujoco.MjData(model)


def settle(model, data, seconds):
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, data)


@pytest.mark.parametrize("name", ["psm_scissor.xml", "psm_grasper.xml", "scene.xml",
                                  "tool_scissor.xml", "tool_grasper.xml"])
def test_models_compile(name):
    model = mujoco.MjModel.from_xml_path(str(MODEL_DIR / name))
    assert model.nq > 0


@pytest.mark.parametrize("tool", ["scissor", "grasper"])
def test_names_and_tool_selection(tool):
    model = load_psm(tool)
    names = [model.actuator(i).name for i in range(model.nu)]
    assert names == [*ARM_JOINTS, "jaw"]
    for site in ("rcm", "tool_tip"):
        model.site(site)
    assert all(model.geom(i).contype == 0 for i in range(model.ngeom)
               if not model.geom(i).name.startswith("tool_"))
    model.geom("tool_blade_1" if tool == "scissor" else "tool_pad_1")
    with pytest.raises(ValueError):
        psm_path("laser")


def test_two_prefixed_psms_share_a_scene():
    model, _ = two_psm_scene()
    assert model.nu == 14
    for pre in ("psm1_", "psm2_"):
        model.actuator(pre + "jaw")
        model.site(pre + "tool_tip")


@pytest.mark.parametrize("side", [1, -1])
def test_joint_limits_hold(side):
    model = load_psm()
    data = mujoco.MjData(model)
    lo, hi = model.actuator_ctrlrange.T
    data.ctrl[:] = hi + 1.0 if side > 0 else lo - 1.0  # targets beyond range
    settle(model, data, 2.0)
    jr = model.jnt_range[:8]
    assert np.all(data.qpos[:8] <= jr[:, 1] + 1e-6) and np.all(data.qpos[:8] >= jr[:, 0] - 1e-6)
    # and the limits still hold against the dVRK's peak joint torques (N m, N) pushing outward
    data.qfrc_applied[:6] = side * np.array([3.3, 3.3, 9.9, 0.33, 0.25, 0.2])
    settle(model, data, 2.0)
    over = side * (data.qpos[:6] - jr[:6, 1 if side > 0 else 0])
    assert np.all(over < 0.01)


@pytest.mark.parametrize("axis", [None, DOWN])
def test_ik_reaches_sheet_grid(axis):
    for pre in ("psm1_", "psm2_"):
        model, data = two_psm_scene()  # fresh: the other tool must not be in the way
        ctl = PsmController(model, data, pre)
        ctl.reset(ctl.solve(GRID[0], axis))
        mujoco.mj_forward(model, data)
        kin, sim = [], []
        for target in GRID:
            q = ctl.move_to(target, axis)
            assert np.all(q >= ctl.lo) and np.all(q <= ctl.hi)
            kin.append(np.linalg.norm(ctl.fk(q) - target))
            settle(model, data, 0.3)
            sim.append(np.linalg.norm(ctl.tip_pos - target))
            if axis is not None:
                z = data.site_xmat[ctl.site].reshape(3, 3)[:, 2]
                assert z @ np.array(DOWN) > np.cos(np.radians(0.5))
        assert max(kin) < 1e-6, pre
        assert max(sim) < 5e-4, pre


def test_ik_respects_limits_for_unreachable_target():
    model, data = two_psm_scene()
    ctl = PsmController(model, data, "psm1_")
    q = ctl.solve((0.0, 0.6, -0.3))
    assert np.all(q >= ctl.lo) and np.all(q <= ctl.hi)
    assert np.isclose(q[2], ctl.hi[2])  # fully inserted towards it


def test_shaft_passes_through_rcm_while_moving():
    model, data = two_psm_scene()
    ctl = PsmController(model, data, "psm1_")
    ctl.reset(ctl.solve((0.0, 0.0, 0.0), DOWN))
    mujoco.mj_forward(model, data)
    rcm, shaft = model.site("psm1_rcm").id, model.geom("psm1_shaft").id
    worst = 0.0
    for k in range(500):  # 1 s circle of radius 40 mm, ~250 mm/s
        t = k * model.opt.timestep
        ctl.move_to((0.04 * np.cos(2 * np.pi * t), 0.04 * np.sin(2 * np.pi * t), 0.0), DOWN)
        mujoco.mj_step(model, data)
        r = data.site_xpos[rcm] - data.geom_xpos[shaft]
        u = data.geom_xmat[shaft].reshape(3, 3)[:, 2]
        worst = max(worst, np.linalg.norm(r - (r @ u) * u))
    assert worst < 1e-4
    assert ctl.rcm_error() < 1e-4


@pytest.mark.parametrize("tool", ["scissor", "grasper"])
def test_jaws_open_and_close(tool):
    model = load_psm(tool)
    data = mujoco.MjData(model)
    ctl = PsmController(model, data)
    ctl.reset([0, 0, 0.1, 0, 0, 0])
    j1, j2 = model.joint("tool_jaw_1").qposadr[0], model.joint("tool_jaw_2").qposadr[0]
    for opening in (1.0, 0.0, 0.5, 9.0):
        ctl.set_jaw(opening)
        settle(model, data, 0.5)
        expected = min(opening, 1.396)
        assert abs(data.qpos[j1] + data.qpos[j2] - expected) < 1e-3
        assert abs(data.qpos[j1] - data.qpos[j2]) < 1e-3  # symmetric blades
