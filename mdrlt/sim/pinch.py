"""Pinch points: slots that hold a patch of sheet vertices rigidly at a target, switched at run
time.

A slot grasps a vertex and every free vertex whose rest position lies within the jaw radius
(`SimConfig.jaw_radius_mm`) of it, like grasper jaws closing on a patch of gauze (the Berkeley
tensioner grabs the 3 x 3 points within ~31.6 of its 500 units); the patch then translates
rigidly with the slot's target. Three mechanisms hold a vertex the same way (a vertex has no
rotation, so a translational weld is a full weld):
- "kinematic" (default): held vertices are driven exactly: before every physics step
  (`apply`) their slide joints are set to the target with zero velocity, and a large armature
  keeps the step's forces from moving them. Nothing is added to the system, so the M + K solve
  of the discrete integrator stays as well conditioned as the free sheet's (stiff servos on a
  patch make it ~3x slower per step, docs/calibration.md).
- "servo": three stiff position actuators per patch vertex, retargeted onto the vertex's own
  slide joints (`actuator_trnid`), gains switched on and off. No constraint rows.
- "weld": a connect equality per patch vertex between the slot's mocap anchor and the vertex
  body (`eq_obj2id`, `eq_data`, `eq_active`). Solved as constraints: slower; lags at large dt.
Idle actuators and equalities point at the still `pinch_park` body. Grasping holds the patch
where it is, and releasing only switches the holds off, so neither jolts the sheet.
"""

from __future__ import annotations

import mujoco
import numpy as np

from mdrlt.config import SheetConfig, SimConfig
from mdrlt.sim.sheet import SheetMesh

#: armature (kg) of a kinematically held vertex's joints: ~3e5 vertex masses of the default sheet
HELD_ARMATURE_KG = 1.0


def patch_capacity(sheet: SheetConfig, sim: SimConfig) -> int:
    """The most vertices one slot's jaws can hold on this sheet's grid."""
    dx, dy = sheet.spacing_mm
    r = sim.jaw_radius_mm
    i = np.arange(-int(r // dx) - 1, int(r // dx) + 2) * dx
    j = np.arange(-int(r // dy) - 1, int(r // dy) + 2) * dy
    return int((np.hypot(*np.meshgrid(i, j)) <= r + 1e-9).sum())


class PinchSlots:
    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, mesh: SheetMesh,
                 sheet: SheetConfig, sim: SimConfig):
        self.model, self.data, self.mesh, self.cfg = model, data, mesh, sim
        self.n, self.capacity = sim.pin_slots, patch_capacity(sheet, sim)
        self.vertex = np.full(self.n, -1)  #: the grasped (centre) vertex of each slot
        self.patch: list[np.ndarray] = [np.zeros(0, int)] * self.n  #: every vertex held
        self._offset = [np.zeros((0, 3))] * self.n  #: patch vertices minus the centre (m)
        self._target = np.zeros((self.n, 3))  #: where each slot holds its centre vertex (m)
        self._park_jnt = model.joint("pinch_park").id
        self._park_body = model.body("pinch_park").id
        self._rest_m = np.column_stack([mesh.rest_mm / 1000.0, np.zeros(mesh.n_vert)])
        self._armature0 = model.dof_armature.copy()
        self._kin_q = self._kin_v = np.zeros(0, int)  # qpos / dof addresses held kinematically
        self._kin_val = np.zeros(0)  # their targets (joint displacements, m)
        self._kin_slot: dict[int, slice] = {}  # each live slot's part of _kin_val
        shape = (self.n, self.capacity)
        if sim.pinch == "kinematic":
            pass
        elif sim.pinch == "servo":
            self._act = model.actuator("pin0_0_x").id + np.arange(3 * self.n * self.capacity
                                                                  ).reshape(*shape, 3)
        else:
            self._eq = model.equality("pin0_0").id + np.arange(self.n * self.capacity
                                                              ).reshape(shape)
            self._mocap = np.array([model.body_mocapid[model.body(f"pin{k}_anchor").id]
                                    for k in range(self.n)])
        self.release_all()

    def jaw_patch(self, vertex: int) -> np.ndarray:
        """The free vertices the jaws hold when they close on `vertex` (it first), none held by
        another slot."""
        d = np.linalg.norm(self.mesh.rest_mm - self.mesh.rest_mm[vertex], axis=1)
        near = np.flatnonzero((d <= self.cfg.jaw_radius_mm + 1e-9) & (self.mesh.vert_body > 0))
        near = near[~np.isin(near, self.held()) & (near != vertex)]
        return np.concatenate([[vertex], near[np.argsort(d[near], kind="stable")]]
                              )[:self.capacity].astype(int)

    def held(self, but: int | None = None) -> np.ndarray:
        """Every vertex some slot (other than `but`) holds."""
        others = [p for k, p in enumerate(self.patch) if k != but]
        return np.concatenate([np.zeros(0, int), *others]).astype(int)

    def hold(self, slot: int, vertex: int, target_m=None):
        """Close the slot's jaws on `vertex` and its patch, holding them where they are now,
        with the centre vertex at `target_m` (default: where it is now)."""
        if self.mesh.vert_body[vertex] == 0:
            raise ValueError(f"vertex {vertex} is pinned to the world already")
        self.free(slot)
        patch = self.jaw_patch(vertex)
        xpos = self.data.flexvert_xpos[self.mesh.vert_adr + patch]
        self.vertex[slot], self.patch[slot] = vertex, patch
        self._offset[slot] = xpos - xpos[0]
        m, k = self.model, len(patch)
        if self.cfg.pinch == "kinematic":
            m.dof_armature[self._dofs(patch)] = HELD_ARMATURE_KG
            self._refresh_constants()
        elif self.cfg.pinch == "servo":
            acts = self._act[slot, :k]
            m.actuator_trnid[acts, 0] = self.mesh.vert_jnt[patch][:, None] + np.arange(3)
            m.actuator_gainprm[acts, 0] = self.cfg.servo_kp
            m.actuator_biasprm[acts, 1] = -self.cfg.servo_kp
            m.actuator_biasprm[acts, 2] = -self.cfg.servo_kv
        else:
            eqs = self._eq[slot, :k]
            m.eq_obj2id[eqs] = self.mesh.vert_body[patch]
            m.eq_data[eqs, :6] = 0.0
            m.eq_data[eqs, :3] = self._offset[slot]  # on the mocap; the vertex at its origin
            self.data.eq_active[eqs] = 1
        self.move(slot, xpos[0].copy() if target_m is None else target_m)

    def grip(self, slot: int) -> tuple[int, np.ndarray, np.ndarray] | None:
        """What a slot holds, to hold it again (`hold_as`): its centre vertex, the patch's
        offsets from it (m) and its target (m); None where it is open."""
        if self.vertex[slot] < 0:
            return None
        return int(self.vertex[slot]), self._offset[slot].copy(), self._target[slot].copy()

    def hold_as(self, slot: int, grip: tuple[int, np.ndarray, np.ndarray]):
        """Hold what `grip` recorded, exactly, at its target: on another vertex than now,
        closed there (the model's fields as a grasp there sets them) with its patch offsets
        (kinematic holds only)."""
        vertex, offset, target = grip
        if self.vertex[slot] != vertex:
            if self.cfg.pinch != "kinematic":
                raise ValueError(f"a {self.cfg.pinch!r} pinch cannot close on another vertex "
                                 "from a record")
            self.hold(slot, vertex)
            self._offset[slot] = offset.copy()
        self.move(slot, target.copy())

    def move(self, slot: int, target_m):
        """Move a held patch so that its centre vertex's target is `target_m` (world, m)."""
        if self.vertex[slot] < 0:
            return
        self._target[slot] = target_m
        if self.cfg.pinch == "kinematic":
            sl = self._kin_slot.get(slot)
            if sl is None:  # just grasped
                self._gather()
            else:  # every physics step with arm-driven tools: only this slot's targets
                self._kin_val[sl] = self._joint_targets(slot).ravel()
        elif self.cfg.pinch == "servo":
            self.data.ctrl[self._act[slot, :len(self.patch[slot])]] = self._joint_targets(slot)
        else:
            self.data.mocap_pos[self._mocap[slot]] = target_m

    def _refresh_constants(self):
        """The discrete integrator reads armature through the model's constants: recompute
        them (mj_setConst overwrites qpos, so the state is kept and positions recomputed)."""
        m, d, spec = self.model, self.data, mujoco.mjtState.mjSTATE_INTEGRATION
        state = np.empty(mujoco.mj_stateSize(m, spec))
        mujoco.mj_getState(m, d, state, spec)
        mujoco.mj_setConst(m, d)
        mujoco.mj_setState(m, d, state, spec)
        mujoco.mj_kinematics(m, d)
        mujoco.mj_flex(m, d)

    def _dofs(self, patch: np.ndarray) -> np.ndarray:
        return (self.model.jnt_dofadr[self.mesh.vert_jnt[patch]][:, None] + np.arange(3)).ravel()

    def _joint_targets(self, slot: int) -> np.ndarray:
        """(P, 3) slide-joint displacements that put the slot's patch on its target."""
        return self._target[slot] + self._offset[slot] - self._rest_m[self.patch[slot]]

    def _gather(self):
        """Collect every kinematically held joint and its target (on grasp and release)."""
        live = [k for k in range(self.n) if self.vertex[k] >= 0]
        jnt = self.mesh.vert_jnt[np.concatenate([np.zeros(0, int)] + [self.patch[k] for k in live])]
        self._kin_q = (self.model.jnt_qposadr[jnt][:, None] + np.arange(3)).ravel()
        self._kin_v = (self.model.jnt_dofadr[jnt][:, None] + np.arange(3)).ravel()
        self._kin_val = np.concatenate([np.zeros(0)] +
                                       [self._joint_targets(k).ravel() for k in live])
        ends = np.cumsum([0] + [3 * len(self.patch[k]) for k in live])
        self._kin_slot = {k: slice(a, b) for k, a, b in zip(live, ends[:-1], ends[1:])}

    def apply(self):
        """Put kinematically held vertices on their targets (call before each physics step)."""
        if len(self._kin_q):
            self.data.qpos[self._kin_q] = self._kin_val
            self.data.qvel[self._kin_v] = 0.0

    def target(self, slot: int) -> np.ndarray:
        """Where the slot holds its centre vertex (world, m)."""
        return self._target[slot].copy()

    def free(self, slot: int):
        """Open the slot's jaws (the patch is let go where it is)."""
        m = self.model
        if self.cfg.pinch == "kinematic":
            if self.vertex[slot] >= 0:
                d = self._dofs(self.patch[slot])
                m.dof_armature[d] = self._armature0[d]
                self._refresh_constants()
        elif self.cfg.pinch == "servo":
            acts = self._act[slot]
            m.actuator_trnid[acts, 0] = self._park_jnt
            m.actuator_gainprm[acts, 0] = 0.0
            m.actuator_biasprm[acts, 1:3] = 0.0
            self.data.ctrl[acts] = 0.0
        else:
            self.data.eq_active[self._eq[slot]] = 0
            m.eq_obj2id[self._eq[slot]] = self._park_body
        self.vertex[slot] = -1
        self.patch[slot] = np.zeros(0, int)
        self._offset[slot] = np.zeros((0, 3))
        if self.cfg.pinch == "kinematic":
            self._gather()

    def release_all(self):
        for k in range(self.n):
            self.free(k)
