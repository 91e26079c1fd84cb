"""Pinch-point searches: SDRLT (one policy per sampled point) and, later, MDRLT."""
