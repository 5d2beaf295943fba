"""Grasp synthesis: parallel-jaw grasps on planar facets and antipodal ones on curved faces, and
suction grasps, in the part frame."""

from ._facets import Facets as Facets
from ._suction import SuctionConfig as SuctionConfig
from ._suction import suction_grasps as suction_grasps
from ._synthesis import GraspConfig as GraspConfig
from ._synthesis import GraspSet as GraspSet
from ._synthesis import antipodal_grasps as antipodal_grasps
from ._synthesis import parallel_grasps as parallel_grasps
from ._synthesis import part_grasps as part_grasps
