"""Grasper jaws hold a patch: it moves rigidly with the gripper and lets go without a jolt."""

from dataclasses import replace

import numpy as np
import pytest

from mdrlt.config import Config, SimConfig
from mdrlt.sim.pinch import patch_capacity
from mdrlt.sim.simulator import CuttingSim

SMALL = replace(Config().with_sheet(vertices=(13, 13)), sim=SimConfig(jaw_radius_mm=12.0))  # 3 x 3


def test_default_jaws_hold_the_3x3_patch():
    assert patch_capacity(Config().sheet, SimConfig()) == 9
    assert patch_capacity(Config().sheet, SimConfig(jaw_radius_mm=0.0)) == 1


@pytest.mark.parametrize("pinch", ["kinematic", "servo", "weld"])
def test_patch_moves_rigidly_with_the_gripper(pinch):
    sim = CuttingSim(replace(SMALL, sim=replace(SMALL.sim, pinch=pinch)))
    sim.settle(0.5)
    sim.grasp((50.0, 50.0))
    patch = sim.pins.patch[sim.gripper_slot]
    assert len(patch) == 9
    before = sim.vertex_positions_mm()[patch].copy()
    move = np.array([3.0, -2.0, 1.0])
    sim.move_gripper(sim.pins.target(sim.gripper_slot) * 1000.0 + move)
    sim.settle(1.0)
    after = sim.vertex_positions_mm()[patch]
    np.testing.assert_allclose(after - before, np.broadcast_to(move, after.shape),
                               atol={"kinematic": 1e-4, "servo": 0.15, "weld": 0.6}[pinch])


def test_release_does_not_move_the_sheet():
    sim = CuttingSim(SMALL)
    sim.settle(2.0)
    sim.grasp((40.0, 60.0))
    sim.settle(0.5)
    held = sim.vertex_positions_mm().copy()
    sim.release()
    sim.settle(0.5)
    assert np.abs(sim.vertex_positions_mm() - held).max() < 0.05


def test_fixed_pin_and_gripper_patches_do_not_share_vertices():
    sim = CuttingSim(SMALL)
    sim.pin((50.0, 50.0))
    sim.grasp((58.0, 50.0))
    a, b = sim.pins.patch[0], sim.pins.patch[sim.gripper_slot]
    assert len(a) == 9 and len(b) > 0 and not set(a) & set(b)


def test_arm_driven_grasper_moves_its_patch_rigidly():
    sim = CuttingSim(replace(SMALL, sim=replace(SMALL.sim, tools="arm")))
    sim.grasp((50.0, 50.0))  # set-up: the grasper is placed closed on the vertex
    patch = sim.pins.patch[sim.gripper_slot]
    before = sim.vertex_positions_mm()[patch].copy()
    move = np.array([3.0, -2.0, 2.0])
    sim.move_gripper(sim.pins.target(sim.gripper_slot) * 1000.0 + move)
    sim.settle(1.5)
    after = sim.vertex_positions_mm()[patch]
    assert len(patch) == 9
    spread = (after - before) - (after - before).mean(axis=0)
    assert np.abs(spread).max() < 1e-3  # all together ...
    np.testing.assert_allclose((after - before).mean(axis=0), move, atol=0.3)  # ... to the target
