"""Pure geometry (no MuJoCo): contours, the built-in testbed, loaders and segmentation."""

from mdrlt.contours.contour import Contour, region_of_path
from mdrlt.contours.io import load_contour, save_contour_json
from mdrlt.contours.segments import (Segment, candidate_orders, joint_points, plan_path,
                                     split_segments)
from mdrlt.contours.testbed import describe, get_testbed, testbed_names

__all__ = ["Contour", "Segment", "candidate_orders", "describe", "get_testbed", "joint_points",
           "load_contour", "plan_path", "region_of_path", "save_contour_json", "split_segments",
           "testbed_names"]
