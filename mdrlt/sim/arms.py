"""Two dVRK-like PSMs in the cutting scene: one with the scissor cuts, one with the grasper pinches.

`arm_scene(xml)` builds the scene (SimConfig.tools = "arm") from the cutting scene's MJCF with
MjSpec: a visual table top below the sheet, the two PSMs on pedestals with their RCMs 0.13 m
high, 20 mm outside the sheet's left (scissor) and right (grasper) edges, so that both reach all
of it; all arm contacts off (the sheet has none either).

`ToolArm` moves one tool tip in Cartesian space: a speed-limited path of waypoints (or a target
that jumps, for the cut), IK at every physics step with the tool pointing down
(`PsmController`, which keeps the RCM), and servo targets with velocity and inertia feed-forward
(the servos are position actuators; without it they lag ~2 v / bandwidth, 2 mm at 100 mm/s).
"""

from __future__ import annotations

import functools

import mujoco
import numpy as np

from mdrlt.sim.psm import DOWN, PsmController, attach_psm

#: tool -> (name prefix, RCM position (m), rotation about z (rad)); the base lies along -x rotated
PLACEMENT = {"scissor": ("psm1_", (-0.02, 0.05, 0.13), 0.0),
             "grasper": ("psm2_", (0.12, 0.05, 0.13), np.pi)}
#: tool -> where its tip waits (m): above the sheet's edge on the arm's side
PARK_M = {"scissor": (-0.005, 0.05, 0.015), "grasper": (0.105, 0.05, 0.015)}
HOVER_Z_M = 0.015  #: tools travel this high above the sheet plane
SPEED_M_S = 0.2  #: tool-tip speed along a path (lifts, transits, tension moves)
JAW_OPEN, JAW_CLOSED = 1.0, 0.05  #: grasper opening (rad): commanded open, counts as closed below
_TABLE_TOP_Z = -0.06
_MOUNT = (-0.57, 0.0, -0.09)  # bottom centre of a PSM's mount box, in the PSM's frame
_FLOOR_Z = -0.2


def _rot_z(angle: float) -> np.ndarray:
    c, s = np.cos(angle), np.sin(angle)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def _attach(spec: mujoco.MjSpec, tool: str) -> None:
    prefix, rcm, yaw = PLACEMENT[tool]
    attach_psm(spec, prefix, tool, pos=rcm, quat=(np.cos(yaw / 2), 0, 0, np.sin(yaw / 2)))


@functools.lru_cache(maxsize=None)
def _alone(tool: str) -> mujoco.MjModel:
    """The PSM carrying `tool` placed as in the scene, alone: for fast IK and forward kinematics."""
    spec = mujoco.MjSpec()
    _attach(spec, tool)
    return spec.compile()


def arm_scene(xml: str) -> mujoco.MjModel:
    """The cutting scene of `xml` with a table and the two PSMs (see module docstring)."""
    spec = mujoco.MjSpec.from_string(xml)
    box = mujoco.mjtGeom.mjGEOM_BOX
    spec.worldbody.add_geom(name="table", type=box, pos=[0.05, 0.05, _TABLE_TOP_Z - 0.01],
                            size=[0.25, 0.2, 0.01], material="floor", contype=0,
                            conaffinity=0, group=1)
    for tool, (prefix, rcm, yaw) in PLACEMENT.items():
        _attach(spec, tool)
        top = rcm[2] + _MOUNT[2]
        foot = np.asarray(rcm) + _rot_z(yaw) @ np.array([_MOUNT[0], 0.0, 0.0])
        spec.worldbody.add_geom(name=prefix + "pedestal", type=box,
                                pos=[foot[0], foot[1], (top + _FLOOR_Z) / 2],
                                size=[0.04, 0.04, (top - _FLOOR_Z) / 2],
                                rgba=[0.3, 0.3, 0.32, 1], contype=0, conaffinity=0, group=1)
    for g in spec.geoms:
        if g.name.startswith(tuple(p for p, _, _ in PLACEMENT.values())):
            g.contype = g.conaffinity = 0
    return spec.compile()


class ToolArm:
    """One PSM whose tool tip (pointing down) follows a Cartesian target (m, world frame)."""

    feedforward = True  #: False: plain position servos (for comparison)

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, tool: str):
        prefix = PLACEMENT[tool][0]
        self.model, self.data = model, data
        self.ik = PsmController(model, data, prefix)  # commands the scene's servos
        alone = _alone(tool)
        self._solver = PsmController(alone, mujoco.MjData(alone), prefix)  # IK, FK
        self.park = np.array(PARK_M[tool], float)
        jaws = [model.joint(prefix + f"tool_jaw_{k}").id for k in (1, 2)]
        self._jaw_q, self._jaw_d = model.jnt_qposadr[jaws], model.jnt_dofadr[jaws]
        self._vec, self._res = np.zeros(model.nv), np.zeros(model.nv)
        self.path: list[np.ndarray] = []

    def reset(self, tip_m=None, jaw: float = 0.0) -> None:
        """At rest with the tip at `tip_m` (default: the park position), jaws at `jaw`; call
        mj_forward afterwards."""
        self.target = self.park.copy() if tip_m is None else np.asarray(tip_m, float).copy()
        self.path = []
        self.q_des = self._solver.solve(self.target, DOWN)
        self.v_des = np.zeros(6)
        self._fresh = False
        self.ik.reset(self.q_des)
        self.data.qpos[self._jaw_q] = jaw / 2
        self.data.qvel[self._jaw_d] = 0.0
        self.ik.set_jaw(jaw)
        m, act = self.model, self.ik.act
        self._kp = m.actuator_gainprm[act, 0]
        self._kd = -m.actuator_biasprm[act, 2] + m.dof_damping[self.ik.dadr]

    def go(self, *waypoints) -> None:
        """Follow straight lines through `waypoints` at SPEED_M_S."""
        self.path = [np.asarray(w, float) for w in waypoints]

    def track(self, target_m) -> None:
        """Jump the target to `target_m` (the tip gets there in one step if it can)."""
        self.path = []
        self.target = np.asarray(target_m, float).copy()
        self._fresh = True

    def travel(self, target_m) -> None:
        """Lift, move over `target_m` at hover height, descend to it."""
        self.go(hover(self.target), hover(target_m), target_m)

    def lift(self) -> None:
        self.go(hover(self.target))

    @property
    def moving(self) -> bool:
        return bool(self.path)

    def control(self, h: float) -> None:
        """Servo targets for the next physics step of length `h` (s)."""
        if self.path:
            d = self.path[0] - self.target
            n = np.linalg.norm(d)
            reach = SPEED_M_S * h
            self.target = self.target + (d if n <= reach else d * (reach / n))
            if n <= reach:
                self.path.pop(0)
            self._fresh = True
        if self._fresh:
            q = self._solver.solve(self.target, DOWN, q0=self.q_des + self.v_des * h)
            self._fresh = False
        else:
            q = self.q_des
        v = (q - self.q_des) / h
        self._vec[self.ik.dadr] = (v - self.v_des) / h
        mujoco.mj_mulM(self.model, self.data, self._res, self._vec)
        ff = (self._kd * v + self._res[self.ik.dadr]) / self._kp if self.feedforward else 0.0
        self.ik.command(q + ff)
        self.q_des, self.v_des = q, v

    def tip(self) -> np.ndarray:
        """The tool tip's position (m) at the current joint positions."""
        return self._solver.fk(self.data.qpos[self.ik.qadr])

    def set_jaw(self, opening: float) -> None:
        self.ik.set_jaw(opening)

    @property
    def jaw(self) -> float:
        """Current total jaw opening (rad)."""
        return float(self.data.qpos[self._jaw_q].sum())


def hover(p) -> np.ndarray:
    """`p` lifted to the travel height (never lowered)."""
    return np.array([p[0], p[1], max(p[2], HOVER_Z_M)], float)


class ArmTools:
    """The scissor arm and the grasper arm of one simulation."""

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData):
        self.scissor = ToolArm(model, data, "scissor")
        self.grasper = ToolArm(model, data, "grasper")

    def reset(self) -> None:
        self.scissor.reset()
        self.grasper.reset()

    def control(self, h: float) -> None:
        self.scissor.control(h)
        self.grasper.control(h)
