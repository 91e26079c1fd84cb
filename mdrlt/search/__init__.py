"""Pinch-point searches: SDRLT (one policy per sampled point), MDRLT-1 and MDRLT-2 (one per
segment, MDRLT-2 with fixed pins at the joints); see `mdrlt.search.multipoint`."""
