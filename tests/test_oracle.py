"""The tension oracle: on a contour where a pull helps, it finds an offset that beats holding
still; schedules ramp offsets in and keep them across strokes of one grasp."""

import numpy as np

from mdrlt.config import Config
from mdrlt.contours import Contour
from mdrlt.episode import CutPlan, Episode
from mdrlt.policies.oracle import OffsetSchedule, best_constant_offset, best_stroke_offsets, offset_grid
from mdrlt.sim.simulator import CuttingSim

# a straight cut 10 mm beside the gripper: the flap between them follows the pinch point
LINE = Contour("line", np.array([[40.0, 100.0], [40.0, 0.0]]), closed=False)
PINCH = (50.0, 50.0)


def test_schedule_ramps_in_and_holds():
    plan = CutPlan((0,), False).with_pinch(PINCH)
    cfg = Config().with_sheet(vertices=(9, 9)).nominal()
    ep = Episode(LINE, plan, cfg)
    sched = OffsetSchedule(((4.0, -2.0),), ramp_points=4)
    seen = []
    while not ep.done:
        seen.append(sched(ep))
        ep.move_gripper(seen[-1])
        ep.step()
    np.testing.assert_allclose(seen[0], [1.0, -0.5])
    np.testing.assert_allclose(seen[3], [4.0, -2.0])
    np.testing.assert_allclose(ep.gripper_displacement_mm()[:2], [4.0, -2.0])


def test_oracle_finds_an_offset_that_beats_holding_still():
    cfg = Config().nominal()
    sim = CuttingSim(cfg)
    plan = CutPlan((0,), False).with_pinch(PINCH)
    grid = offset_grid(2.0, 3)
    best, table = best_constant_offset(LINE, plan, cfg, grid, sim)
    hold = table[(0.0, 0.0)]
    assert best != (0.0, 0.0) and table[best] < 0.9 * hold, table
    seq, score, runs = best_stroke_offsets(LINE, plan, cfg, grid, sim, start=best)
    assert score <= table[best] and runs == len(grid)
