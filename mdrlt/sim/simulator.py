"""`CuttingSim`: one gauze sheet, a scissor, fixed pins and a gripper, in MuJoCo.

Positions the user gives are in mm in the sheet frame (origin at the lower-left corner, z up);
the model works in metres. With SimConfig.tools = "kinematic" the scissor's tip teleports along
the trajectory; at each point the sheet is cut where it currently lies under the tip
(`SheetCut.material_under`) and the cut is recorded in rest (material) coordinates.

With tools = "arm" two PSMs (`mdrlt.sim.arms`) carry the tools, stepped with the sheet. `cut_at`
commands the scissor arm to the point, runs the point's `steps_per_point` physics steps (which the
following `step` call then skips) and cuts where the tool tip actually is; a point far from the
tool (a new stroke) is first reached by lifting, travelling and descending. The grasper arm opens,
travels to the vertex, closes, and only then does its pinch slot hold the vertex, which from then
on follows the grasper's tip. At sim time 0 (an episode's set-up) the grasper is placed closed on
its vertex directly.
"""

from __future__ import annotations

import copy
import functools
from typing import Callable

import mujoco
import numpy as np

from mdrlt.config import Config, SheetConfig, SimConfig
from mdrlt.sim.arms import JAW_CLOSED, JAW_OPEN, ArmTools
from mdrlt.sim.pinch import PinchSlots
from mdrlt.sim.scene import compile_scene
from mdrlt.sim.sheet import SheetCut, SheetMesh

_PARK_Z = -0.3  # where idle tools wait (m)
_APPROACH_M = 0.003  # a cut point this far (or 2 steps) from the scissor is travelled to first
_GRASP_TOL_M = 0.0005  # the grasper closes on a vertex once its tip is this close
_WAIT_S = 3.0  # an arm move taking longer marks the episode unstable
_BADQPOS, _BADQVEL, _BADQACC = (int(mujoco.mjtWarning.mjWARN_BADQPOS),
                                int(mujoco.mjtWarning.mjWARN_BADQVEL),
                                int(mujoco.mjtWarning.mjWARN_BADQACC))


@functools.lru_cache(maxsize=8)
def _mesh(sheet: SheetConfig, sim: SimConfig) -> SheetMesh:
    return SheetMesh.from_model(compile_scene(sheet, sim), sheet.vertices)


class CuttingSim:
    """The physics of one cutting episode. Reuse it across episodes with `reset`."""

    def __init__(self, config: Config | None = None):
        self.config = config or Config()
        sheet, sim = self.config.sheet, self.config.sim
        self.model = copy.copy(compile_scene(sheet, sim))
        self.data = mujoco.MjData(self.model)
        self.mesh = _mesh(sheet, sim)
        spacing = min(sheet.spacing_mm)
        self.cut = SheetCut(self.model, self.mesh,
                            recent_steps=int(np.ceil(2 * spacing / self.config.cut.step_mm)) + 2)
        self.pins = PinchSlots(self.model, self.data, self.mesh, sheet, sim)
        self.gripper_slot = sim.pin_slots - 1
        self._scissor = self.model.body_mocapid[self.model.body("scissor").id]
        self._gripper = self.model.body_mocapid[self.model.body("gripper").id]
        vb = self.mesh.vert_body
        self._vert_bodies = np.unique(vb[vb > 0])
        self._vert_dofs = np.isin(self.model.dof_bodyid, self._vert_bodies)
        self.arms = ArmTools(self.model, self.data) if sim.tools == "arm" else None
        self._mass0 = self.model.body_mass.copy()
        self._damp0 = self.model.dof_damping.copy()
        self._fixed: list[int] = []
        self.reset()

    # ----------------------------------------------------------------- episode
    def reset(self, young_scale: float = 1.0, mass_scale: float = 1.0):
        """Back to the flat, uncut, unpinned sheet at rest (with this trial's material)."""
        m = self.model
        m.body_mass[:] = self._mass0
        m.dof_damping[:] = self._damp0
        if mass_scale != 1.0:
            m.body_mass[self._vert_bodies] *= mass_scale
            m.dof_damping[self._vert_dofs] = self._damp0[self._vert_dofs] * mass_scale
            mujoco.mj_setConst(m, self.data)
        mujoco.mj_resetData(m, self.data)
        self.cut.reset(stiffness_scale=young_scale)
        self.pins.release_all()
        self._fixed = []
        self.data.mocap_pos[self._scissor] = [0, 0, _PARK_Z if self.arms else -_PARK_Z]
        self.data.mocap_pos[self._gripper] = [0, 0, _PARK_Z]
        self.unstable = False
        self._ahead = 0  # physics steps cut_at ran ahead of the caller's step()
        self._grip_offset: np.ndarray | None = None  # held vertex minus grasper tip (m)
        self._track_err: list[float] = []
        if self.arms:
            self.arms.reset()
        mujoco.mj_forward(m, self.data)

    def step(self, n: int = 1):
        """Advance the physics n steps (in arm mode less those cut_at already ran for its
        point); marks the episode unstable instead of raising."""
        if self.arms:
            done = min(n, self._ahead)
            self._ahead -= done
            n -= done
        self._advance(n)

    def _advance(self, n: int):
        if self.arms:
            for _ in range(n):
                self._arm_step()
        else:
            for _ in range(n):
                self.pins.apply()
                mujoco.mj_step(self.model, self.data)
        w = self.data.warning
        if w[_BADQPOS].number or w[_BADQVEL].number or w[_BADQACC].number:
            self.unstable = True

    def _arm_step(self):
        self.arms.control(self.model.opt.timestep)
        if self._grip_offset is not None:
            self.pins.move(self.gripper_slot, self.arms.grasper.tip() + self._grip_offset)
        self.pins.apply()
        mujoco.mj_step(self.model, self.data)

    def _wait(self, done: Callable[[], bool]):
        """Step the arms and the sheet until `done()`; marks the episode unstable if it takes
        longer than _WAIT_S."""
        for _ in range(int(round(_WAIT_S / self.model.opt.timestep))):
            if done():
                return
            self._advance(1)
        self.unstable = True

    def settle(self, seconds: float | None = None):
        secs = self.config.sim.settle_s if seconds is None else seconds
        self.step(int(round(secs / self.model.opt.timestep)))

    @property
    def time_s(self) -> float:
        return float(self.data.time)

    # ----------------------------------------------------------------- cutting
    def cut_at(self, blade_mm, previous_material_mm=None):
        """Move the scissor tip to `blade_mm` (x, y in the sheet plane) and cut the material
        under it; returns the cut's rest position (mm), or None where no material was there."""
        cut = self.config.cut
        blade = np.array([blade_mm[0] / 1000.0, blade_mm[1] / 1000.0, 0.0])
        if self.arms:
            blade = self._move_scissor(blade)
        self.cut.clock += 1
        xpos = self.data.flexvert_xpos[self.mesh.vert_adr:self.mesh.vert_adr + self.mesh.n_vert]
        mat = self.cut.material_under(xpos, blade, cut.reach_mm / 1000.0, cut.capture_mm / 1000.0)
        if mat is not None:
            self.cut.cut_along(previous_material_mm, mat, cut.kerf_mm / 2)
        if not self.arms:
            self.data.mocap_pos[self._scissor] = blade
        return mat

    def _move_scissor(self, target: np.ndarray) -> np.ndarray:
        """Drive the scissor arm to `target` over one trajectory point; returns its actual tip."""
        arm, cut = self.arms.scissor, self.config.cut
        if np.linalg.norm(arm.target - target) > max(_APPROACH_M, 2e-3 * cut.step_mm):
            arm.travel(target)
            self._wait(lambda: not arm.moving)
        arm.track(target)
        n = cut.steps_per_point
        self._advance(n)
        self._ahead += n
        tip = arm.tip()
        self._track_err.append(float(np.linalg.norm(tip - target)))
        return tip

    def tool_tracking_error_mm(self) -> dict:
        """RMS and max distance (mm) between the commanded and the actual scissor tip over the
        cut points since reset (zeros with kinematic tools, which are exact)."""
        e = np.asarray(self._track_err) * 1000.0
        if not len(e):
            return dict(rms=0.0, max=0.0, points=0)
        return dict(rms=float(np.sqrt(np.mean(e ** 2))), max=float(e.max()), points=len(e))

    def lift_scissor(self):
        if self.arms:
            self.arms.scissor.lift()
        else:
            self.data.mocap_pos[self._scissor] = [0, 0, -_PARK_Z]

    # ----------------------------------------------------------- pinch points
    def pin(self, point_mm) -> int:
        """Weld the vertex nearest `point_mm` to the world where it is now; returns the vertex."""
        v = self.mesh.nearest_vertex(point_mm, free_only=True)
        if v in self.pins.held():
            return v
        if len(self._fixed) >= self.gripper_slot:
            raise ValueError(f"at most {self.gripper_slot} fixed pins (SimConfig.pin_slots - 1)")
        self.pins.hold(len(self._fixed), v)
        self._fixed.append(v)
        return v

    def grasp(self, point_mm) -> int:
        """Close the gripper on the vertex nearest `point_mm` that no fixed pin holds (and on its
        jaw patch), where it is now."""
        v = self.mesh.nearest_vertex(point_mm, free_only=True,
                                     exclude=self.pins.held(but=self.gripper_slot))
        if self.arms:
            self._arm_grasp(v)
        else:
            self.pins.hold(self.gripper_slot, v)
            self.data.mocap_pos[self._gripper] = self.pins.target(self.gripper_slot)
        return v

    def _arm_grasp(self, v: int):
        """Open, travel to vertex `v`, close on it; then hold it where it is."""
        arm = self.arms.grasper
        self._let_go()
        adr = self.mesh.vert_adr + v

        def at_vertex() -> bool:
            arm.track(self.data.flexvert_xpos[adr])
            return (arm.jaw < JAW_CLOSED and
                    np.linalg.norm(arm.tip() - self.data.flexvert_xpos[adr]) < _GRASP_TOL_M)

        if self.data.time == 0.0:  # set-up: the sheet is at rest, place the grasper closed on it
            arm.reset(self.data.flexvert_xpos[adr], jaw=0.0)
            mujoco.mj_forward(self.model, self.data)
        else:
            arm.travel(self.data.flexvert_xpos[adr].copy())
            self._wait(lambda: not arm.moving)
            arm.set_jaw(0.0)
            self._wait(at_vertex)
        self.pins.hold(self.gripper_slot, v)
        self._grip_offset = self.pins.target(self.gripper_slot) - arm.tip()

    def _let_go(self):
        self.pins.free(self.gripper_slot)
        self._grip_offset = None
        self.arms.grasper.set_jaw(JAW_OPEN)

    def move_gripper(self, target_mm):
        """Move the closed gripper (and the vertex it holds) to `target_mm` (x, y, z)."""
        t = np.asarray(target_mm, float) / 1000.0
        if self.arms:  # the held vertex follows the grasper's tip
            self.arms.grasper.go(t - (0.0 if self._grip_offset is None else self._grip_offset))
            return
        self.pins.move(self.gripper_slot, t)
        self.data.mocap_pos[self._gripper] = t

    def release(self):
        if self.arms:  # open and lift clear of the sheet (the arm moves during later steps)
            self._let_go()
            self.arms.grasper.lift()
            return
        self.pins.free(self.gripper_slot)
        self.data.mocap_pos[self._gripper] = [0, 0, _PARK_Z]

    @property
    def gripper_vertex(self) -> int:
        return int(self.pins.vertex[self.gripper_slot])

    @property
    def fixed_pins(self) -> list[int]:
        return list(self._fixed)

    # --------------------------------------------------------------- accessors
    def vertex_positions_mm(self) -> np.ndarray:
        """(V, 3) current vertex positions in mm."""
        a = self.mesh.vert_adr
        return self.data.flexvert_xpos[a:a + self.mesh.n_vert] * 1000.0

    def pieces(self) -> int:
        return self.cut.pieces()
