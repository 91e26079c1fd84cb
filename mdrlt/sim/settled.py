"""Settled sheets from a cache: an episode's set-up restored instead of stepped again.

Settling (`CuttingSim.settle`, `settle_s` of physics) is most of a reset's cost. The settled
state depends only on the sim's `Config`, the trial's young/mass scales, the fixed pins and the
grasp point, so `settle(sim, key)` keeps it per key in a bounded LRU (process-wide, `CACHE`).

The caller first replays the cheap set-up (`sim.reset`, `sim.pin`, `sim.grasp`: they set model
fields such as `actuator_trnid` that the data state does not hold), then calls `settle`. On a
miss it steps as `CuttingSim.settle` does and records the integration state (qpos, qvel,
warm start, ctrl, mocap, eq_active, time, ...) and the warning counters one step before the end;
on a hit it restores that state and runs the last step. Running that step, rather than restoring
the end state, recomputes every derived quantity (`flexvert_xpos`, contacts, ...) exactly as the
settled sheet had them, so the episode that follows is the same, bit for bit (tests check it).

Arm-driven tools (`SimConfig.tools = "arm"`) keep controller state in Python and always settle.
"""

from __future__ import annotations

import collections
import threading
from dataclasses import dataclass

import mujoco
import numpy as np

_STATE = mujoco.mjtState.mjSTATE_INTEGRATION


@dataclass(frozen=True)
class SimState:
    state: np.ndarray  #: mj_getState(mjSTATE_INTEGRATION) one step before the end
    warnings: np.ndarray  #: data.warning.number at that point
    warning_info: np.ndarray  #: data.warning.lastinfo
    unstable: bool


class StateCache:
    """A bounded, thread-safe LRU of simulation states (`maxsize=0`: off); `CACHE` holds settled
    sheets, `mdrlt.branching.PREFIXES` cut prefixes."""

    def __init__(self, maxsize: int = 64):
        self.maxsize = maxsize
        self._entries: collections.OrderedDict = collections.OrderedDict()
        self._lock = threading.Lock()
        self.hits = self.misses = 0

    def __len__(self) -> int:
        return len(self._entries)

    def clear(self):
        with self._lock:
            self._entries.clear()
            self.hits = self.misses = 0

    def get(self, key) -> SimState | None:
        with self._lock:
            entry = self._entries.get(key)
            if entry is None:
                self.misses += 1
            else:
                self.hits += 1
                self._entries.move_to_end(key)
            return entry

    def put(self, key, entry: SimState):
        if self.maxsize <= 0:
            return
        with self._lock:
            self._entries[key] = entry
            self._entries.move_to_end(key)
            while len(self._entries) > self.maxsize:
                self._entries.popitem(last=False)


CACHE = StateCache()


def setup_key(young_scale: float, mass_scale: float, fixed_pins_mm, grasp_mm) -> tuple:
    """What an episode's set-up is made of, as a hashable key (the sim's Config is added)."""
    def point(p):
        return tuple(float(x) for x in p)
    return (float(young_scale), float(mass_scale), tuple(point(p) for p in fixed_pins_mm),
            None if grasp_mm is None else point(grasp_mm))


def settle(sim, key, cache: StateCache | None = None) -> bool:
    """Settle `sim` (already reset, pinned and grasping as `key` says) for `settle_s`, from the
    cache where it holds `key`; returns True on a hit. A miss steps as `CuttingSim.settle`."""
    cache = CACHE if cache is None else cache
    n = int(round(sim.config.sim.settle_s / sim.model.opt.timestep))
    if sim.arms is not None or n < 1 or cache.maxsize <= 0:
        sim.settle()
        return False
    full_key = (sim.config, key)
    entry = cache.get(full_key)
    if entry is not None:
        restore(sim, entry)
    else:
        sim.step(n - 1)
        cache.put(full_key, capture(sim))
    sim.step(1)
    return entry is not None


def capture(sim) -> SimState:
    """The sim's MuJoCo integration state, warning counters and instability flag."""
    m, d = sim.model, sim.data
    state = np.empty(mujoco.mj_stateSize(m, _STATE))
    mujoco.mj_getState(m, d, state, _STATE)
    return SimState(state, d.warning.number.copy(), d.warning.lastinfo.copy(), bool(sim.unstable))


def restore(sim, entry: SimState):
    """Put `capture`'s record back (derived quantities are not recomputed)."""
    m, d = sim.model, sim.data
    mujoco.mj_setState(m, d, entry.state, _STATE)
    d.warning.number[:] = entry.warnings
    d.warning.lastinfo[:] = entry.warning_info
    sim.unstable = entry.unstable
