"""The cutting scene with two PSM arms (SimConfig.tools = "arm"): model, IK, RCM, grasping, cuts."""

from dataclasses import replace

import mujoco
import numpy as np
import pytest

from mdrlt.config import Config, SheetConfig, SimConfig
from mdrlt.contours import load_contour, split_segments
from mdrlt.episode import CutPlan, Episode
from mdrlt.sim.arms import JAW_CLOSED, PLACEMENT, ToolArm
from mdrlt.sim.psm import DOWN, PsmController
from mdrlt.sim.scene import compile_scene
from mdrlt.sim.simulator import CuttingSim

ARM = SimConfig(tools="arm")
# a stiff sheet, so that where material lies now and where it rests agree to well under 1 mm
SMALL_ARM = replace(Config(sheet=SheetConfig(vertices=(13, 13), material="isotropic", young_pa=1e5)),
                    sim=ARM)
PREFIXES = [p for p, _, _ in PLACEMENT.values()]


@pytest.fixture(scope="module")
def sim():
    return CuttingSim(SMALL_ARM)


def arm_joints(model, prefix):
    return [model.joint(prefix + n).id for n in
            ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "tool_jaw_1")]


def test_arm_scene_compiles_with_both_tools_and_keeps_the_kinematic_scene():
    cfg = Config()
    arm, kin = compile_scene(cfg.sheet, ARM), compile_scene(cfg.sheet, cfg.sim)
    for pre in PREFIXES:
        arm.actuator(pre + "jaw"), arm.site(pre + "rcm"), arm.site(pre + "tool_tip")
    arm.geom("table"), arm.camera("top"), arm.camera("oblique")
    with pytest.raises(KeyError):
        kin.actuator("psm1_jaw")
    assert arm.nu == kin.nu + 14 and not arm.geom_contype.any() and not arm.geom_conaffinity.any()
    for name in ("scissor", "gripper", "pinch_park"):  # the kinematic scene's names stay
        arm.body(name)
    d = mujoco.MjData(arm)
    mujoco.mj_kinematics(arm, d)
    assert all(0.1 <= d.site_xpos[arm.site(p + "rcm").id][2] <= 0.15 for p in PREFIXES)


def test_ik_reaches_the_whole_sheet_with_both_arms(sim):
    axis = np.linspace(0.0, 0.1, 11)
    for pre in PREFIXES:
        ctl = PsmController(sim.model, sim.data, pre)
        for z in (0.0, -0.015):  # the sheet plane and a deep sag
            for x in axis:
                for y in axis:
                    q = ctl.solve((x, y, z), DOWN)
                    assert np.all(q >= ctl.lo) and np.all(q <= ctl.hi)
                    assert np.linalg.norm(ctl.fk(q) - (x, y, z)) < 1e-6, (pre, x, y, z)


def test_joint_limits_hold_against_commands_beyond_range(sim):
    m, d = sim.model, sim.data
    sim.reset()
    for side in (1, -1):
        for pre in PREFIXES:
            for name in ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw", "jaw"):
                d.ctrl[m.actuator(pre + name).id] = side * 10.0
        for _ in range(100):
            mujoco.mj_step(m, d)
        for pre in PREFIXES:
            j = arm_joints(m, pre)
            q, (lo, hi) = d.qpos[m.jnt_qposadr[j]], m.jnt_range[j].T
            assert np.all(q <= hi + 1e-3) and np.all(q >= lo - 1e-3), (side, pre)
    sim.reset()


def test_tool_tip_tracks_a_cut_and_the_shaft_keeps_the_rcm(sim):
    sim.reset()
    sim.settle(0.2)
    worst = 0.0
    for k in range(60):  # a 60 mm arc at the cutting speed (1 mm per 10 ms step)
        a = k / 30.0
        sim.cut_at((50 + 30 * np.cos(a), 20 + 30 * np.sin(a)))
        sim.step()
        worst = max(worst, *(getattr(sim.arms, t).ik.rcm_error() for t in ("scissor", "grasper")))
    assert worst < 1e-4
    e = sim.tool_tracking_error_mm()
    assert e["points"] == 60 and e["rms"] < 0.5 and e["max"] < 1.0


def test_cut_happens_where_the_tool_tip_actually_is(sim, monkeypatch):
    monkeypatch.setattr(ToolArm, "feedforward", False)  # plain servos: the tip lags ~2 mm
    sim.reset()
    sim.settle(0.2)
    offsets = []
    for k in range(40):
        target = (30.0 + k, 50.0)
        mat = sim.cut_at(target, None)
        sim.step()
        tip = sim.arms.scissor.tip()[:2] * 1000
        offsets.append((np.linalg.norm(tip - target), np.linalg.norm(mat - tip)))
    lag, miss = np.array(offsets[10:]).T
    assert lag.min() > 1.0  # the arm is behind its command ...
    assert miss.max() < 0.5 * lag.min()  # ... and the sheet is cut under the tip, not the command


def test_grasper_holds_a_vertex_only_when_closed_on_it_and_releases_it(sim, monkeypatch):
    sim.reset()
    sim.settle(1.0)
    arm, slot = sim.arms.grasper, sim.gripper_slot
    log = []
    step = sim._arm_step
    monkeypatch.setattr(sim, "_arm_step", lambda: (log.append(
        (sim.pins.vertex[slot], arm.jaw, arm.tip().copy())), step()))
    v = sim.grasp([60, 40])
    vertex = sim.vertex_positions_mm()[v] / 1000
    assert sim.pins.vertex[slot] == v and arm.jaw < JAW_CLOSED
    assert np.linalg.norm(arm.tip() - vertex) < 5e-4
    assert len(log) > 10 and all(h < 0 for h, _, _ in log)  # travelling: nothing held
    moved = vertex * 1000 + [4, 3, 2]
    sim.move_gripper(moved)
    sim.settle(0.3)
    assert np.linalg.norm(sim.vertex_positions_mm()[v] - moved) < 0.1  # follows the tip
    log.clear()
    sim.release()
    sim.step(30)
    assert sim.pins.vertex[slot] < 0 and arm.jaw > 0.5
    assert arm.tip()[2] > sim.vertex_positions_mm()[v][2] / 1000 + 0.01  # lifted clear
    assert all(h < 0 for h, _, _ in log)
    assert np.linalg.norm(sim.vertex_positions_mm()[v] - moved) > 1.0  # let go


def test_moving_between_pinch_points_leaves_the_sheet_still(sim):
    sim.reset()
    sim.settle(1.5)
    before = sim.vertex_positions_mm().copy()
    t0 = sim.time_s
    sim.grasp([50, 50])
    sim.release()
    sim.grasp([30, 60])
    sim.step(20)
    assert sim.time_s - t0 > 0.5  # the grasper really travelled
    assert np.abs(sim.vertex_positions_mm() - before).max() < 0.01
    assert np.abs(sim.data.qvel[sim._vert_dofs]).max() < 1e-3


def test_arm_cut_scores_like_the_kinematic_cut():
    c = load_contour("H")
    plan = CutPlan(tuple(range(len(split_segments(c)))), False)
    out = {}
    for tools in ("kinematic", "arm"):
        ep = Episode(c, plan, replace(Config(), sim=SimConfig(tools=tools)), seed=1)
        out[tools] = (ep.run().symmetric_difference_mm2, ep.sim.tool_tracking_error_mm())
    (kin, kin_err), (arm, arm_err) = out["kinematic"], out["arm"]
    assert abs(arm - kin) <= 0.1 * kin
    assert kin_err == dict(rms=0.0, max=0.0, points=0)
    assert arm_err["points"] == sum(len(s) for s in ep.trajectory)
    assert arm_err["rms"] <= 0.5 and arm_err["max"] <= 1.0
