"""Assemble the cutting scene's MJCF (mdrlt/models/cutting/scene.xml) from the configuration."""

from __future__ import annotations

import functools
from string import Template

import mujoco

from mdrlt import models
from mdrlt.config import SheetConfig, SimConfig
from mdrlt.sim.arms import arm_scene
from mdrlt.sim.material import apply_membrane
from mdrlt.sim.pinch import patch_capacity

MODELS_DIR = models.path()
SCENE_TEMPLATE = models.path("cutting", "scene.xml")

_ROW_RANGES = {  # flexcomp <pin gridrange="x0 y0 x1 y1"> per named border row
    "bottom": lambda nx, ny: (0, 0, nx - 1, 0),
    "top": lambda nx, ny: (0, ny - 1, nx - 1, ny - 1),
    "left": lambda nx, ny: (0, 0, 0, ny - 1),
    "right": lambda nx, ny: (nx - 1, 0, nx - 1, ny - 1),
}


def scene_xml(sheet: SheetConfig, sim: SimConfig) -> str:
    """The scene's MJCF text for these settings."""
    nx, ny = sheet.vertices
    if nx < 3 or ny < 3:
        raise ValueError("the sheet needs at least 3 x 3 vertices")
    w, h = (s / 1000.0 for s in sheet.size_mm)
    unknown = set(sheet.pinned_rows) - set(_ROW_RANGES)
    if unknown:
        raise ValueError(f"unknown pinned rows {sorted(unknown)}; use {sorted(_ROW_RANGES)}")
    pins = "\n      ".join(
        '<pin gridrange="{} {} {} {}"/>'.format(*_ROW_RANGES[r](nx, ny)) for r in sheet.pinned_rows)
    servos = welds = weld_bodies = ""
    holds = [(k, i) for k in range(sim.pin_slots) for i in range(patch_capacity(sheet, sim))]
    if sim.pinch == "kinematic":
        pass
    elif sim.pinch == "servo":
        servos = "".join(f'\n    <position name="pin{k}_{i}_{a}" joint="pinch_park" kp="0" kv="0"/>'
                         for k, i in holds for a in "xyz")
    elif sim.pinch == "weld":
        weld_bodies = "".join(f'\n    <body name="pin{k}_anchor" mocap="true" pos="0 0 -0.3"/>'
                              for k in range(sim.pin_slots))
        sr = sim.weld_solref
        welds = "".join(f'\n    <connect name="pin{k}_{i}" body1="pin{k}_anchor" body2="pinch_park" '
                        f'anchor="0 0 0" active="false" solref="{sr[0]} {sr[1]}" '
                        f'solimp="0.999 0.9999 0.001"/>' for k, i in holds)
    else:
        raise ValueError(f"unknown pinch mechanism {sim.pinch!r}; use kinematic, servo or weld")
    fields = dict(
        timestep=sim.timestep_s, gravity=-sheet.gravity_m_s2, cx=w / 2, cy=h / 2,
        cam_top_z=max(w, h) * 1.35, cam_obl_y=-0.9 * h, cam_obl_z=0.9 * max(w, h),
        nx=nx, ny=ny, dx=w / (nx - 1), dy=h / (ny - 1), mass=sheet.mass_kg,
        radius=min(w / (nx - 1), h / (ny - 1)) * 0.1, young=sheet.young_pa,
        poisson=sheet.poisson, thickness=sheet.thickness_m,
        elastic_damping=sheet.elastic_damping_s, pins=pins, servos=servos, welds=welds,
        weld_bodies=weld_bodies)
    return Template(SCENE_TEMPLATE.read_text()).substitute(fields)


@functools.lru_cache(maxsize=8)
def compile_scene(sheet: SheetConfig, sim: SimConfig) -> mujoco.MjModel:
    """Compile the scene once per setting (with the PSM arms if `sim.tools` is "arm");
    callers must copy it before changing it."""
    if sim.tools not in ("kinematic", "arm"):
        raise ValueError(f"unknown tools {sim.tools!r}; use kinematic or arm")
    xml = scene_xml(sheet, sim)
    model = arm_scene(xml) if sim.tools == "arm" else mujoco.MjModel.from_xml_string(xml)
    if sheet.material != "isotropic":  # MuJoCo compiles the isotropic law itself
        apply_membrane(model, sheet)
    # Per-vertex air damping (c = m / tau); MJCF's joint damping of flexcomp can't be set per dof.
    gauze = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, "gauze")
    start, num = model.flex_vertadr[gauze], model.flex_vertnum[gauze]
    for body in set(model.flex_vertbodyid[start:start + num].tolist()) - {0}:
        adr, n = model.body_dofadr[body], model.body_dofnum[body]
        model.dof_damping[adr:adr + n] = model.body_mass[body] / sheet.damping_time_s
    return model
