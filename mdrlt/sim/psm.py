"""dVRK-like PSM arm: model loading, attachment into a scene, and a Cartesian (IK) controller.

The MJCF lives in ``mdrlt/models/psm`` (see its README). Names inside one PSM: joints and
actuators ``yaw pitch insertion roll wrist_pitch wrist_yaw`` (+ actuator ``jaw``, the total jaw
opening), sites ``rcm`` and ``tool_tip``; an attached PSM carries its prefix on every name.
"""

from __future__ import annotations

from pathlib import Path

import mujoco
import numpy as np

from mdrlt import models

MODEL_DIR = models.path("psm")
TOOLS = ("scissor", "grasper")
ARM_JOINTS = ("yaw", "pitch", "insertion", "roll", "wrist_pitch", "wrist_yaw")
DOWN = (0.0, 0.0, -1.0)
# Largest IK step per joint (rad, rad, m, rad, rad, rad): keeps the linearisation honest.
_MAX_STEP = np.array([0.2, 0.2, 0.03, 0.5, 0.5, 0.5])
# Null-space pull of the redundant joints (roll, wrist) towards 0 per IK iteration.
_POSTURE = np.array([0.0, 0.0, 0.0, 0.3, 0.3, 0.3])


def _cross(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Cross product of two 3-vectors (np.cross is slow on small arrays)."""
    return np.array([a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2],
                     a[0] * b[1] - a[1] * b[0]])


def psm_path(tool: str = "scissor") -> Path:
    """Path of the loadable MJCF of a PSM with `tool` ("scissor" or "grasper")."""
    if tool not in TOOLS:
        raise ValueError(f"unknown PSM tool {tool!r}; choose one of {TOOLS}")
    return MODEL_DIR / f"psm_{tool}.xml"


def psm_spec(tool: str = "scissor") -> mujoco.MjSpec:
    """A fresh MjSpec of one PSM (origin at the RCM, shaft along -z at zero pose)."""
    return mujoco.MjSpec.from_file(str(psm_path(tool)))


def load_psm(tool: str = "scissor") -> mujoco.MjModel:
    """Compiled model of one PSM with `tool`."""
    return mujoco.MjModel.from_xml_path(str(psm_path(tool)))


def attach_psm(parent: mujoco.MjSpec, prefix: str, tool: str = "scissor", pos=(0, 0, 0),
               quat=(1, 0, 0, 0), body: mujoco.MjsBody | None = None) -> mujoco.MjsFrame:
    """Attach a PSM to `parent` (world or `body`) with its RCM at `pos`, rotated by `quat`.

    All its names get `prefix` (e.g. "psm1_"); pass the same prefix to PsmController.
    """
    frame = (body or parent.worldbody).add_frame(pos=list(pos), quat=list(quat))
    return parent.attach(psm_spec(tool), frame=frame, prefix=prefix)


class PsmController:
    """Damped least-squares IK moving the ``tool_tip`` site of one PSM; writes position targets.

    Works on any model that contains the PSM (names prefixed by `prefix`). The IK runs on a
    private MjData (a copy of ``data.qpos``), so solving never disturbs the simulation.
    """

    def __init__(self, model: mujoco.MjModel, data: mujoco.MjData, prefix: str = "",
                 damping: float = 1e-4, tol: float = 1e-7, max_iter: int = 50,
                 axis_weight: float = 0.05, margin: float = 1e-4):
        self.model, self.data, self.prefix = model, data, prefix
        self.damping, self.tol, self.max_iter = damping, tol, max_iter
        self.axis_weight = axis_weight
        jnt = [model.joint(prefix + n).id for n in ARM_JOINTS]
        self.qadr = model.jnt_qposadr[jnt].copy()
        self.dadr = model.jnt_dofadr[jnt].copy()
        self.lo, self.hi = model.jnt_range[jnt].T + np.array([[margin], [-margin]])
        self.act = np.array([model.actuator(prefix + n).id for n in ARM_JOINTS])
        self.jaw_act = model.actuator(prefix + "jaw").id
        self.jaw_range = model.actuator_ctrlrange[self.jaw_act].copy()
        self.site = model.site(prefix + "tool_tip").id
        self.rcm_site = model.site(prefix + "rcm").id
        self.shaft_body = model.body(prefix + "shaft").id
        self._d = mujoco.MjData(model)
        self._jacp, self._jacr = np.zeros((3, model.nv)), np.zeros((3, model.nv))
        self.q = np.clip(data.qpos[self.qadr], self.lo, self.hi)
        # Depth below the RCM, at zero pose, of the tip and of the wrist-pitch axis (for the seed).
        self._sync()
        self._kinematics(np.zeros(6))
        rot, rcm = self._rcm_frame()
        wrist = model.body(prefix + "wrist_pitch_link").id
        self._depth0_tip = -(rot.T @ (self._d.site_xpos[self.site] - rcm))[2]
        self._depth0_wrist = -(rot.T @ (self._d.xpos[wrist] - rcm))[2]
        self._wrist_len = self._depth0_tip - self._depth0_wrist

    def _sync(self) -> None:
        d = self._d
        d.qpos[:], d.mocap_pos[:], d.mocap_quat[:] = (
            self.data.qpos, self.data.mocap_pos, self.data.mocap_quat)

    def _rcm_frame(self):
        d = self._d
        return d.site_xmat[self.rcm_site].reshape(3, 3), d.site_xpos[self.rcm_site].copy()

    def _kinematics(self, q: np.ndarray) -> None:
        d = self._d
        d.qpos[self.qadr] = q
        mujoco.mj_kinematics(self.model, d)
        mujoco.mj_comPos(self.model, d)

    def fk(self, q) -> np.ndarray:
        """Tool-tip world position for arm joints `q` (other joints as in ``data``)."""
        self._sync()
        self._kinematics(np.asarray(q, float))
        return self._d.site_xpos[self.site].copy()

    def solve(self, target_pos, axis=None, q0=None) -> np.ndarray:
        """Arm joint targets (6,) putting the tool tip at `target_pos` (world, m).

        axis: optional world direction for the tool's z axis (out of the jaws), e.g. DOWN to
        keep the tool pointing down. q0: start guess (default: the last solution; if that does
        not converge, a straight-wrist guess aiming the shaft at the target). Joint limits are
        respected (joints at a limit are frozen while pushed outward).
        """
        self._sync()
        target = np.asarray(target_pos, float)
        axis = None if axis is None else np.asarray(axis, float) / np.linalg.norm(axis)
        q, res = self._iterate(self.q if q0 is None else np.asarray(q0, float), target, axis)
        if res > 1e-5:
            q2, res2 = self._iterate(self._seed(target, axis), target, axis)
            if res2 < res:
                q = q2
        self.q = q
        return q.copy()

    def _seed(self, target, axis) -> np.ndarray:
        """Straight wrist, roll 0, shaft aimed from the RCM at the target (or at the wrist)."""
        self._kinematics(self.q)
        rot, rcm = self._rcm_frame()
        aim = target if axis is None else target - self._wrist_len * axis
        p = rot.T @ (aim - rcm)
        dist = max(np.linalg.norm(p), 1e-9)
        u = p / dist  # = R_x(yaw) R_y(pitch) (0, 0, -1)
        depth0 = self._depth0_tip if axis is None else self._depth0_wrist
        q = [np.arctan2(u[1], -u[2]), -np.arcsin(np.clip(u[0], -1, 1)), dist - depth0, 0, 0, 0]
        return np.clip(q, self.lo, self.hi)

    def _iterate(self, q, target, axis):
        """Damped least squares from `q`; returns (q, residual)."""
        m, d = self.model, self._d
        q = np.clip(q, self.lo, self.hi)
        for _ in range(self.max_iter):
            self._kinematics(q)
            err = target - d.site_xpos[self.site]
            mujoco.mj_jacSite(m, d, self._jacp, self._jacr, self.site)
            jac = self._jacp[:, self.dadr]
            if axis is not None:
                z = d.site_xmat[self.site].reshape(3, 3)[:, 2]
                e_rot = _cross(z, axis)  # rotation taking z towards axis
                if z @ axis < 0:
                    e_rot /= max(np.sqrt(e_rot @ e_rot), 1e-9)
                jr = self._jacr[:, self.dadr]
                jr -= np.outer(z, z @ jr)  # rotation about z itself is free
                jac = np.vstack([jac, self.axis_weight * jr])
                err = np.concatenate([err, self.axis_weight * e_rot])
            res = np.sqrt(err @ err)
            if res < self.tol:
                break
            q = np.clip(q + self._step(jac, err, q), self.lo, self.hi)
        return q, res

    def _step(self, jac: np.ndarray, err: np.ndarray, q: np.ndarray) -> np.ndarray:
        """DLS step plus, in the task's null space, a pull of roll and wrist towards 0."""
        free = np.ones(len(q), bool)
        reg = self.damping**2 * np.eye(len(err))
        for _ in range(len(q)):
            jf = jac * free
            pull = -_POSTURE * q * free
            # = J+ err + (1 - J+ J) pull, with J+ = J^T (J J^T + reg)^-1
            dq = pull + jf.T @ np.linalg.solve(jf @ jf.T + reg, err - jf @ pull)
            blocked = free & (((q <= self.lo) & (dq < 0)) | ((q >= self.hi) & (dq > 0)))
            if not blocked.any():
                break
            free &= ~blocked
        return dq / max(1.0, np.max(np.abs(dq) / _MAX_STEP))

    def command(self, q) -> None:
        """Write arm joint targets `q` (6,) to the position actuators."""
        self.data.ctrl[self.act] = q

    def move_to(self, target_pos, axis=None) -> np.ndarray:
        """solve() and command() in one call; returns the joint targets."""
        q = self.solve(target_pos, axis)
        self.command(q)
        return q

    def set_jaw(self, opening: float) -> None:
        """Command the total jaw opening (rad, 0 = closed), clipped to the actuator range."""
        self.data.ctrl[self.jaw_act] = np.clip(opening, *self.jaw_range)

    def reset(self, q) -> None:
        """Place the arm at joints `q` at rest with matching targets (no transient); call
        mj_forward afterwards."""
        self.q = np.clip(np.asarray(q, float), self.lo, self.hi)
        self.data.qpos[self.qadr] = self.q
        self.data.qvel[self.dadr] = 0.0
        self.command(self.q)

    @property
    def tip_pos(self) -> np.ndarray:
        """Current tool-tip world position (from ``data``)."""
        return self.data.site_xpos[self.site].copy()

    def rcm_error(self) -> float:
        """Distance (m) from the rcm site to the tool shaft's axis line, in ``data``."""
        p = self.data.xpos[self.shaft_body]
        u = self.data.xmat[self.shaft_body].reshape(3, 3)[:, 2]
        r = self.data.site_xpos[self.rcm_site] - p
        return float(np.linalg.norm(r - (r @ u) * u))
