"""The shared, pinch-conditioned tensioning policy: one network for every pinch point, fixed pin
set and contour (it observes where it holds: `TensionTaskConfig.site_obs`), trained once over a
pool of tasks; the searches score candidates with it instead of training a policy per candidate
and fine-tune it on the finalists (`SearchProfile.policy = "shared"`).

The shipped policy (`pretrained_policy()`, mdrlt/policies/pretrained/) was trained on the
built-in testbed A-N only, so the Berkeley anchor shapes are contours it has never seen;
`scripts/pretrain_shared.py` retrains it (its README says how it was made).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path

import numpy as np

from mdrlt.config import Config
from mdrlt.contours import Contour, joint_points, split_segments
from mdrlt.envs.pool import TaskPool
from mdrlt.envs.suite import TensionTaskConfig
from mdrlt.policies import sample_pinch_candidates
from mdrlt.search import candidates as cands
from mdrlt.sim.simulator import CuttingSim

PRETRAINED = Path(__file__).parent / "policies" / "pretrained" / "shared_offset8.zip"


@dataclass(frozen=True)
class SharedMdp:
    """The MDP every task of a shared policy has (its observation and action spaces): target
    offsets within +-offset_mm, approached at move_mm per action, the site observation; its
    rewards in percent of the task's hold-still score, less holding still's (`relative`,
    `TaskPool`), in pretraining and fine-tuning alike (the value net carries over)."""

    offset_mm: float = 8.0
    move_mm: float = 1.0
    relative: bool = True

    def pool(self, tasks, name: str = "shared") -> TaskPool:
        """A `TaskPool` of (contour, task) pairs with this MDP's rewards."""
        return TaskPool(tuple(tasks), name=name, relative=self.relative)

    def task(self, **fields) -> TensionTaskConfig:
        return TensionTaskConfig(discrete=False, offset_mm=self.offset_mm, move_mm=self.move_mm,
                                 site_obs=True, **fields)


def pretrained_policy() -> Path:
    """The shipped shared policy file."""
    return PRETRAINED


def pretraining_pool(contours: list[Contour], config: Config, seed: int = 0,
                     whole: int = 2, per_segment: int = 1, d_frac: float = 0.2,
                     mdp: SharedMdp = SharedMdp()) -> TaskPool:
    """Tasks like the searches' candidates, on the nominal sheet, each contour cut in its own
    order: `whole` SDRLT-like pinch points (the whole contour), and per segment `per_segment`
    MDRLT-like local ones without fixed pins and as many with MDRLT-2's pins."""
    nominal = config.nominal()
    mesh = CuttingSim(nominal).mesh
    rng = np.random.default_rng(seed)
    tasks = []
    for c in contours:
        segs = split_segments(c)
        order = tuple(range(len(segs)))
        for p in sample_pinch_candidates(c, mesh, whole, rng):
            tasks.append((c, mdp.task(pinch_mm=p, order=order, config=nominal)))
        if len(segs) < 2:
            continue
        pins = cands.fixed_pins(c, joint_points(c, segs), mesh)
        d = d_frac * min(c.sheet_mm)
        for k, s in enumerate(segs):
            for with_pins in (False, True):
                _, kept = cands.local_candidates(c, s.points, mesh, d, per_segment, rng,
                                                 exclude=pins if with_pins else ())
                for v in kept:
                    tasks.append((c, mdp.task(
                        pinch_mm=tuple(map(float, mesh.rest_mm[v])), segment=k, order=order,
                        fixed_pins_mm=tuple(tuple(map(float, mesh.rest_mm[p])) for p in pins)
                        if with_pins else (), config=nominal)))
    return mdp.pool(tasks)
