"""Typed configuration. Units are in the field names: SI (m, s, kg, Pa) inside the physics,
mm where a user places things on the sheet (contours, pinch points, scores).

Mapping from the seed's (Berkeley) simulator, whose 25 x 25-point cloth spans 500 units:
- 1 Berkeley unit = 0.2 mm on our default 100 mm sheet (500 units -> 100 mm); its 25 x 25 mesh
  is our default vertex count, its 20-unit spacing our 4.17 mm.
- g = -2500 units/update² in an update rule without mass or time step; we use real gravity
  (9.81 m/s²) on a sheet of real mass, and calibrate the membrane stiffness (`young_pa`) so that
  the sag and the cutting error are of the seed's size relative to the sheet (docs/calibration).
- alpha = 0.99 (velocity kept per update) is a damping of 1 % per update; ours is a per-vertex
  damping with time constant `damping_time_s` plus Rayleigh damping of the membrane.
- delta = 0.008 and tau = 1 weigh the spring (constraint) terms; MuJoCo's FEM membrane replaces
  the structural springs with a Saint Venant-Kirchhoff shell of Young's modulus `young_pa`.
- the seed's tearing beyond 100 units (20 % strain) is not modelled: only the scissor removes
  material.
"""

from __future__ import annotations

from dataclasses import dataclass, field, fields, replace
from typing import ClassVar, Literal


@dataclass(frozen=True)
class SheetConfig:
    """The gauze sheet: a MuJoCo 2-D flex grid in the plane z = 0, lower-left corner at the origin."""

    size_mm: tuple[float, float] = (100.0, 100.0)
    vertices: tuple[int, int] = (25, 25)  #: grid points along x and y
    mass_kg: float = 0.002  #: whole sheet (gauze ~ 200 g/m²)
    #: "woven": orthotropic gauze (warp along x, weft along y, low in-plane shear);
    #: "isotropic": the Saint Venant-Kirchhoff membrane of MuJoCo's own flex (G = E / 2(1 + nu))
    material: Literal["woven", "isotropic"] = "woven"
    young_pa: float = 2e4  #: Young's modulus (warp for woven; calibrated, docs/calibration.md)
    poisson: float = 0.3  #: nu_warp,weft
    weft_to_warp: float = 1.0  #: woven: E_weft / E_warp
    shear_to_warp: float = 0.05  #: woven: in-plane shear modulus G / E_warp
    thickness_m: float = 0.0005
    elastic_damping_s: float = 0.002  #: Rayleigh damping coefficient of the membrane
    damping_time_s: float = 0.05  #: per-vertex velocity damping time constant (air, fibres)
    gravity_m_s2: float = 9.81
    pinned_rows: tuple[str, ...] = ("top", "bottom")  #: any of top, bottom, left, right

    @property
    def spacing_mm(self) -> tuple[float, float]:
        return (self.size_mm[0] / (self.vertices[0] - 1), self.size_mm[1] / (self.vertices[1] - 1))


@dataclass(frozen=True)
class SimConfig:
    """Physics stepping and how pinch points hold the sheet."""

    timestep_s: float = 0.01
    settle_s: float = 1.0  #: time the sheet hangs before the cut starts
    #: how pinch points hold vertices: driven exactly ("kinematic"), stiff servos on the vertex's
    #: joints, or a weld (mdrlt/sim/pinch.py)
    pinch: Literal["kinematic", "servo", "weld"] = "kinematic"
    servo_kp: float = 2e4  #: N/m
    servo_kv: float = 2.0  #: N s/m
    pin_slots: int = 8  #: pinch points that can be active at once (fixed pins + gripper)
    #: grasper jaws (and fixed pins) hold every vertex within this rest distance of the grasped
    #: one, as a rigid patch: 6 mm takes the 3 x 3 patch of the default grid, like the
    #: Berkeley tensioner's ~31.6 of 500 units and a dVRK grasper's jaws; 0 = the vertex alone
    jaw_radius_mm: float = 6.0
    weld_solref: tuple[float, float] = (-2e6, -200.0)  #: weld stiffness, damping (MuJoCo solref)
    #: "kinematic": teleported scissor and gripper; "arm": two dVRK-like PSMs move them
    tools: Literal["kinematic", "arm"] = "kinematic"


@dataclass(frozen=True)
class CutConfig:
    """The scissor: its trajectory, speed and blade."""

    step_mm: float = 1.0  #: trajectory resolution (the contour resampled at this step)
    steps_per_point: int = 1  #: physics steps per trajectory point (speed = step / (n dt))
    kerf_mm: float = 1.0  #: width of material the blade removes
    #: the blade cuts the top-most material under it down to this far below the sheet plane:
    #: scissor jaws close through what hangs beneath them (like the Berkeley scissor, which
    #: cuts every point within reach in plan view); docs/calibration.md measures 20 vs 100 mm
    reach_mm: float = 100.0
    capture_mm: float = 2.0  #: the blade catches material edges this close (plan view)
    max_gripper_displacement_mm: float = 10.0  #: tension moves beyond this are ignored
    #: kinematic tools: seconds the sheet hangs unheld (fixed pins apart) while the gripper
    #: travels to the next stroke's pinch point: 0.4, our arm model's regrasp (0.36-0.49 s,
    #: `scripts/regrasp_check.py --arm`); 0: it lets go and grasps at once (arm tools take
    #: their own travel time: a Config with them holds it at 0)
    regrasp_s: float = 0.4

    #: fields added after runs were recorded without them, with the value those runs had: not
    #: recorded while they hold it (`mdrlt.rundir.record`), so those runs still resume
    LATER_FIELDS: ClassVar[dict[str, object]] = {"regrasp_s": 0.0}


@dataclass(frozen=True)
class TrialVariation:
    """Seeded per-trial variation, so that reliability (spread over trials) means something.

    Trial 0 of a seed is not special; every trial draws all three from its own generator.
    """

    young_rel_std: float = 0.1  #: relative std of the membrane stiffness (gauze batch to batch)
    mass_rel_std: float = 0.05  #: relative std of the sheet mass (wetness)
    trajectory_noise_mm: float = 0.1  #: std of a smooth lateral error of the scissor's path

    @staticmethod
    def none() -> "TrialVariation":
        return TrialVariation(0.0, 0.0, 0.0)


@dataclass(frozen=True)
class Config:
    sheet: SheetConfig = field(default_factory=SheetConfig)
    sim: SimConfig = field(default_factory=SimConfig)
    cut: CutConfig = field(default_factory=CutConfig)
    variation: TrialVariation = field(default_factory=TrialVariation)

    def __post_init__(self):
        # the arms take their own travel time and ignore `regrasp_s`: hold it at 0 so that a
        # run records (and resumes) the same whether the library or the CLI made its Config
        if self.sim.tools == "arm" and self.cut.regrasp_s:
            object.__setattr__(self, "cut", replace(self.cut, regrasp_s=0.0))

    def to_dict(self) -> dict:
        """The settings as run directories record them (`mdrlt.rundir.record`)."""
        from mdrlt.rundir import record
        return {f.name: record(getattr(self, f.name)) for f in fields(self)}

    def nominal(self) -> "Config":
        """The same settings without per-trial variation (selection, training)."""
        return replace(self, variation=TrialVariation.none())

    def with_sheet(self, **kw) -> "Config":
        return replace(self, sheet=replace(self.sheet, **kw))
