"""The gauze membrane: an orthotropic St Venant-Kirchhoff material in MuJoCo's flex stiffness,
and the material tests that measure it on the simulated sheet.

MuJoCo's 2-D flex stores, per triangle, a symmetric 3 x 3 quadratic form `K` (first 6 of its 21
`flex_stiffness` numbers, upper triangle, edges in the local order (1,2), (2,0), (0,1)) acting on
the edges' squared-length changes d = L^2 - L0^2. The Green strain is linear in d,
d_a = 2 e_a^T E e_a for rest edge e_a, so any plane-stress law W = 1/2 eps^T C eps (Voigt
eps = (E_xx, E_yy, 2 E_xy)) is exactly such a form: K = 2 A t M^-T C M^-1 with
M_a = 2 (e_x^2, e_y^2, e_x e_y). (The factor 2 is MuJoCo's own convention: with the isotropic
C this reproduces the compiled `flex_stiffness` bit for bit, tests/test_material.py.)
Warp runs along the sheet's x axis, weft along y.
"""

from __future__ import annotations

import copy
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from mdrlt.config import SheetConfig, SimConfig

#: local edges of a triangle, in MuJoCo's order (engine_passive: edges[0])
TRIANGLE_EDGES = ((1, 2), (2, 0), (0, 1))


@dataclass(frozen=True)
class Moduli:
    """In-plane elastic constants (Pa) of the membrane; `poisson` is nu_warp,weft."""

    warp_pa: float
    weft_pa: float
    shear_pa: float
    poisson: float

    @staticmethod
    def of(sheet: SheetConfig) -> "Moduli":
        e, nu = sheet.young_pa, sheet.poisson
        if sheet.material == "isotropic":
            return Moduli(e, e, e / (2 * (1 + nu)), nu)
        if sheet.material == "woven":
            return Moduli(e, e * sheet.weft_to_warp, e * sheet.shear_to_warp, nu)
        raise ValueError(f"unknown material {sheet.material!r}; use woven or isotropic")

    def plane_stress(self) -> np.ndarray:
        """The 3 x 3 stiffness C (Voigt, engineering shear strain)."""
        if not (self.warp_pa > 0 and self.weft_pa > 0 and self.shear_pa > 0):
            raise ValueError("membrane moduli must be positive")
        if self.poisson ** 2 >= self.warp_pa / self.weft_pa:
            raise ValueError("Poisson's ratio too large for these moduli (not positive definite)")
        s = np.array([[1 / self.warp_pa, -self.poisson / self.warp_pa, 0.0],
                      [-self.poisson / self.warp_pa, 1 / self.weft_pa, 0.0],
                      [0.0, 0.0, 1 / self.shear_pa]])
        return np.linalg.inv(s)


def membrane_stiffness(rest_m: np.ndarray, elem: np.ndarray, moduli: Moduli,
                       thickness_m: float) -> np.ndarray:
    """(E, 21) flex_stiffness blocks of triangles `elem` with rest positions `rest_m` (V, 2)."""
    c = moduli.plane_stress()
    p = rest_m[elem]  # (E, 3, 2)
    e = np.stack([p[:, b] - p[:, a] for a, b in TRIANGLE_EDGES], axis=1)  # (E, 3 edges, 2)
    m = 2 * np.stack([e[..., 0] ** 2, e[..., 1] ** 2, e[..., 0] * e[..., 1]], axis=2)
    mi = np.linalg.inv(m)
    v0, v1 = p[:, 1] - p[:, 0], p[:, 2] - p[:, 0]
    area = 0.5 * np.abs(v0[:, 0] * v1[:, 1] - v0[:, 1] * v1[:, 0])
    k = 2 * (area * thickness_m)[:, None, None] * np.einsum("nji,jk,nkl->nil", mi, c, mi)
    out = np.zeros((len(elem), 21))
    out[:, :6] = k[:, *np.triu_indices(3)]
    return out


def apply_membrane(model: mujoco.MjModel, sheet: SheetConfig, flex: str = "gauze"):
    """Write the sheet's membrane law into the compiled model's `flex_stiffness`."""
    f = mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_FLEX, flex)
    vadr, nv = model.flex_vertadr[f], model.flex_vertnum[f]
    ne = model.flex_elemnum[f]
    elem = model.flex_elem[model.flex_elemdataadr[f]:][: 3 * ne].reshape(ne, 3)
    data = mujoco.MjData(model)
    mujoco.mj_kinematics(model, data)
    mujoco.mj_flex(model, data)
    rest = data.flexvert_xpos[vadr:vadr + nv, :2]
    adr = model.flex_stiffnessadr[f]
    model.flex_stiffness[adr:adr + 21 * ne] = membrane_stiffness(
        rest, elem, Moduli.of(sheet), sheet.thickness_m).ravel()


# ------------------------------------------------------------------ material tests
def _test_sheet(sheet: SheetConfig, pinned: tuple[str, ...]):
    """A weightless copy of the sheet's model and its mesh, for a material test."""
    from mdrlt.sim.scene import compile_scene
    from mdrlt.sim.sheet import SheetMesh

    s = replace(sheet, gravity_m_s2=0.0, pinned_rows=pinned)
    model = copy.copy(compile_scene(s, SimConfig()))
    return model, mujoco.MjData(model), SheetMesh.from_model(model, s.vertices)


def _vertex_dofs(model, mesh) -> np.ndarray:
    """(V, 3) dof addresses of each vertex (-1 where pinned)."""
    j = mesh.vert_jnt
    return np.where(j[:, None] >= 0, model.jnt_dofadr[np.maximum(j, 0)][:, None] + np.arange(3), -1)


def uniaxial_test(sheet: SheetConfig, axis: str = "warp", strain: float = 0.01,
                  seconds: float = 8.0) -> dict:
    """Clamp one edge, pull the opposite edge with a uniform traction of E * strain, let the
    sheet come to rest, and measure the strain over the middle fifth (away from the clamp).

    Returns the effective Young's modulus along `axis` (Pa) and the Poisson ratio measured.
    """
    ax = {"warp": 0, "weft": 1}[axis]
    model, data, mesh = _test_sheet(sheet, ("left",) if ax == 0 else ("bottom",))
    rest = mesh.rest_mm / 1000.0
    length, width = rest[:, ax].max(), rest[:, 1 - ax].max()
    e_nominal = Moduli.of(sheet).warp_pa if ax == 0 else Moduli.of(sheet).weft_pa
    force = e_nominal * strain * width * sheet.thickness_m  # total pull (N)
    far = np.isclose(rest[:, ax], length)
    n_far = far.sum()
    share = np.where(np.isclose(rest[far, 1 - ax], 0) | np.isclose(rest[far, 1 - ax], width),
                     0.5, 1.0) / (n_far - 1)  # consistent nodal forces of a uniform traction
    for v, w in zip(np.flatnonzero(far), share):
        data.xfrc_applied[mesh.vert_body[v], ax] = force * w
    for _ in range(int(round(seconds / model.opt.timestep))):
        mujoco.mj_step(model, data)
    pos = data.flexvert_xpos[mesh.vert_adr:mesh.vert_adr + mesh.n_vert, :2]
    u = pos - rest
    mid = (rest[:, ax] > 0.4 * length) & (rest[:, ax] < 0.6 * length) & \
          (rest[:, 1 - ax] > 0.2 * width) & (rest[:, 1 - ax] < 0.8 * width)
    eps_axial = np.polyfit(rest[mid, ax], u[mid, ax], 1)[0]
    eps_lateral = np.polyfit(rest[mid, 1 - ax], u[mid, 1 - ax], 1)[0]
    stress = force / (width * sheet.thickness_m)
    return dict(young_pa=float(stress / eps_axial), poisson=float(-eps_lateral / eps_axial),
                strain=float(eps_axial))


def shear_test(sheet: SheetConfig, shear: float = 0.01) -> dict:
    """Picture-frame test: impose the affine simple shear u_x = gamma y on the whole sheet and
    read the engine's elastic forces; the top edge's x reaction is G gamma W t. The interior's
    residual force shows the field is in equilibrium (it is exact for a homogeneous membrane)."""
    model, data, mesh = _test_sheet(sheet, ())
    rest = mesh.rest_mm / 1000.0
    dofs = _vertex_dofs(model, mesh)
    mujoco.mj_forward(model, data)
    data.qpos[model.jnt_qposadr[mesh.vert_jnt]] = shear * rest[:, 1]
    mujoco.mj_forward(model, data)
    frc = data.qfrc_spring[dofs]
    width, height = rest[:, 0].max(), rest[:, 1].max()
    top = np.isclose(rest[:, 1], height)
    inner = ~(np.isclose(rest, 0).any(axis=1) | np.isclose(rest[:, 0], width) | top)
    tau = -frc[top, 0].sum() / (width * sheet.thickness_m)
    return dict(shear_pa=float(tau / shear),
                interior_residual_n=float(np.abs(frc[inner]).max()))


def measure(sheet: SheetConfig) -> dict:
    """All three tests against the configured moduli."""
    mod = Moduli.of(sheet)
    warp, weft, sh = uniaxial_test(sheet, "warp"), uniaxial_test(sheet, "weft"), shear_test(sheet)
    return dict(material=sheet.material,
                configured=dict(warp_pa=mod.warp_pa, weft_pa=mod.weft_pa, shear_pa=mod.shear_pa,
                                poisson=mod.poisson),
                measured=dict(warp_pa=warp["young_pa"], weft_pa=weft["young_pa"],
                              shear_pa=sh["shear_pa"], poisson_warp=warp["poisson"],
                              poisson_weft=weft["poisson"]),
                ratio=dict(warp=warp["young_pa"] / mod.warp_pa, weft=weft["young_pa"] / mod.weft_pa,
                           shear=sh["shear_pa"] / mod.shear_pa),
                shear_interior_residual_n=sh["interior_residual_n"])
