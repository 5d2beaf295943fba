"""Stable placements on the table and the regrasp graph."""

from ._stable import Placements as Placements
from ._stable import nearest_placement as nearest_placement
from ._stable import regrasp_graph as regrasp_graph
from ._stable import rest_pose as rest_pose
from ._stable import stable_placements as stable_placements
