"""Pinch points: slots that hold one sheet vertex at a target position, switched at run time.

Two mechanisms hold a vertex the same way (a vertex has no rotation, so a translational weld
is a full weld):
- "servo" (default): three stiff position actuators retargeted onto the vertex's own slide
  joints (`actuator_trnid`), gains switched on and off. No constraint rows: fastest.
- "weld": a connect equality between a mocap anchor and the vertex body (`eq_obj2id`,
  `eq_active`). Solved as a constraint: slower, and it lags at large time steps.
Idle slots point at the still `pinch_park` body. Grasping holds a vertex where it is, so it
does not jolt the sheet.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mdrlt.config import SimConfig
from mdrlt.sim.sheet import SheetMesh


class PinchSlots:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, mesh: SheetMesh,
                 sim: SimConfig):
        self.model, self.data, self.mesh, self.cfg = model, data, mesh, sim
        self.n = sim.pin_slots
        self.vertex = np.full(self.n, -1)
        self._park_jnt = model.joint("pinch_park").id
        self._park_body = model.body("pinch_park").id
        self._rest_m = np.column_stack([mesh.rest_mm / 1000.0, np.zeros(mesh.n_vert)])
        if sim.pinch == "servo":
            self._act = model.actuator("pin0_x").id + np.arange(3 * self.n).reshape(self.n, 3)
        else:
            self._eq = np.array([model.equality(f"pin{k}").id for k in range(self.n)])
            self._mocap = np.array([model.body_mocapid[model.body(f"pin{k}_anchor").id]
                                    for k in range(self.n)])
        self.release_all()

    def hold(self, slot: int, vertex: int, target_m=None):
        """Hold `vertex` at `target_m` (default: where it is now)."""
        if self.mesh.vert_body[vertex] == 0:
            raise ValueError(f"vertex {vertex} is pinned to the world already")
        self.free(slot)
        self.vertex[slot] = vertex
        if target_m is None:
            target_m = self.data.flexvert_xpos[self.mesh.vert_adr + vertex].copy()
        m = self.model
        if self.cfg.pinch == "servo":
            acts = self._act[slot]
            m.actuator_trnid[acts, 0] = self.mesh.vert_jnt[vertex] + np.arange(3)
            m.actuator_gainprm[acts, 0] = self.cfg.servo_kp
            m.actuator_biasprm[acts, 1] = -self.cfg.servo_kp
            m.actuator_biasprm[acts, 2] = -self.cfg.servo_kv
        else:
            m.eq_obj2id[self._eq[slot]] = self.mesh.vert_body[vertex]
            m.eq_data[self._eq[slot], :6] = 0.0  # both anchors at the body origins
            self.data.eq_active[self._eq[slot]] = 1
        self.move(slot, target_m)

    def move(self, slot: int, target_m):
        """Move a held vertex's target (world frame, m)."""
        v = self.vertex[slot]
        if v < 0:
            return
        if self.cfg.pinch == "servo":
            self.data.ctrl[self._act[slot]] = np.asarray(target_m) - self._rest_m[v]
        else:
            self.data.mocap_pos[self._mocap[slot]] = target_m

    def target(self, slot: int) -> np.ndarray:
        v = self.vertex[slot]
        if self.cfg.pinch == "servo":
            return self._rest_m[v] + self.data.ctrl[self._act[slot]]
        return self.data.mocap_pos[self._mocap[slot]].copy()

    def free(self, slot: int):
        """Let go of the slot's vertex."""
        m = self.model
        if self.cfg.pinch == "servo":
            acts = self._act[slot]
            m.actuator_trnid[acts, 0] = self._park_jnt
            m.actuator_gainprm[acts, 0] = 0.0
            m.actuator_biasprm[acts, 1:3] = 0.0
            self.data.ctrl[acts] = 0.0
        else:
            self.data.eq_active[self._eq[slot]] = 0
            m.eq_obj2id[self._eq[slot]] = self._park_body
        self.vertex[slot] = -1

    def release_all(self):
        for k in range(self.n):
            self.free(k)
