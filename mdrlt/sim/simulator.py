"""`CuttingSim`: one gauze sheet, a kinematic scissor, fixed pins and a gripper, in MuJoCo.

Positions the user gives are in mm in the sheet frame (origin at the lower-left corner, z up);
the model works in metres. The scissor's tip teleports along the trajectory; at each point the
sheet is cut where it currently lies under the tip (`SheetCut.material_under`) and the cut is
recorded in rest (material) coordinates.
"""

from __future__ import annotations

import copy
import functools

import mujoco
import numpy as np

from mdrlt.config import Config, SheetConfig, SimConfig
from mdrlt.sim.pinch import PinchSlots
from mdrlt.sim.scene import compile_scene
from mdrlt.sim.sheet import SheetCut, SheetMesh

_PARK_Z = -0.3  # where idle tools wait (m)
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
        self.pins = PinchSlots(self.model, self.data, self.mesh, sim)
        self.gripper_slot = sim.pin_slots - 1
        self._scissor = self.model.body_mocapid[self.model.body("scissor").id]
        self._gripper = self.model.body_mocapid[self.model.body("gripper").id]
        vb = self.mesh.vert_body
        self._vert_bodies = np.unique(vb[vb > 0])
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
            m.dof_damping[:] = self._damp0 * mass_scale
            mujoco.mj_setConst(m, self.data)
        mujoco.mj_resetData(m, self.data)
        self.cut.reset(stiffness_scale=young_scale)
        self.pins.release_all()
        self._fixed = []
        self.data.mocap_pos[self._scissor] = [0, 0, -_PARK_Z]
        self.data.mocap_pos[self._gripper] = [0, 0, _PARK_Z]
        self.unstable = False
        mujoco.mj_forward(m, self.data)

    def step(self, n: int = 1):
        """Advance the physics n steps; marks the episode unstable instead of raising."""
        for _ in range(n):
            mujoco.mj_step(self.model, self.data)
        w = self.data.warning
        if w[_BADQPOS].number or w[_BADQVEL].number or w[_BADQACC].number:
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
        self.cut.clock += 1
        xpos = self.data.flexvert_xpos[self.mesh.vert_adr:self.mesh.vert_adr + self.mesh.n_vert]
        mat = self.cut.material_under(xpos, blade, cut.reach_mm / 1000.0, cut.capture_mm / 1000.0)
        if mat is not None:
            self.cut.cut_along(previous_material_mm, mat, cut.kerf_mm / 2)
        self.data.mocap_pos[self._scissor] = blade
        return mat

    def lift_scissor(self):
        self.data.mocap_pos[self._scissor] = [0, 0, -_PARK_Z]

    # ----------------------------------------------------------- pinch points
    def pin(self, point_mm) -> int:
        """Weld the vertex nearest `point_mm` to the world where it is now; returns the vertex."""
        v = self.mesh.nearest_vertex(point_mm, free_only=True)
        if v in self._fixed or v == self.pins.vertex[self.gripper_slot]:
            return v
        if len(self._fixed) >= self.gripper_slot:
            raise ValueError(f"at most {self.gripper_slot} fixed pins (SimConfig.pin_slots - 1)")
        self.pins.hold(len(self._fixed), v)
        self._fixed.append(v)
        return v

    def grasp(self, point_mm) -> int:
        """Close the gripper on the vertex nearest `point_mm`, where it is now."""
        v = self.mesh.nearest_vertex(point_mm, free_only=True)
        self.pins.hold(self.gripper_slot, v)
        self.data.mocap_pos[self._gripper] = self.pins.target(self.gripper_slot)
        return v

    def move_gripper(self, target_mm):
        """Move the closed gripper (and the vertex it holds) to `target_mm` (x, y, z)."""
        t = np.asarray(target_mm, float) / 1000.0
        self.pins.move(self.gripper_slot, t)
        self.data.mocap_pos[self._gripper] = t

    def release(self):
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
