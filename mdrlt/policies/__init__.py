"""Tensioning controllers: callables `controller(episode) -> gripper displacement (mm) | None`."""

from mdrlt.policies.baselines import AnalyticTension, hold_still, sample_pinch_candidates

__all__ = ["AnalyticTension", "hold_still", "sample_pinch_candidates"]
