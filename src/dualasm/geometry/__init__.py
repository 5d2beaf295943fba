"""SE(3) helpers on batched 4x4 arrays, orientation sets, named tolerances."""

from . import tolerances as tolerances
from ._orientations import DEFAULT_SPINS as DEFAULT_SPINS
from ._orientations import DIRECTION_SETS as DIRECTION_SETS
from ._orientations import directions as directions
from ._orientations import frames_along as frames_along
from ._orientations import orientation_set as orientation_set
from ._se3 import Array as Array
from ._se3 import axis_angle_to_matrix as axis_angle_to_matrix
from ._se3 import invert as invert
from ._se3 import make_pose as make_pose
from ._se3 import matrix_to_rpy as matrix_to_rpy
from ._se3 import matrix_to_wxyz as matrix_to_wxyz
from ._se3 import pose_from_xyz_rpy as pose_from_xyz_rpy
from ._se3 import rot_x as rot_x
from ._se3 import rot_y as rot_y
from ._se3 import rot_z as rot_z
from ._se3 import rotation_angle as rotation_angle
from ._se3 import rotation_onto as rotation_onto
from ._se3 import rpy_to_matrix as rpy_to_matrix
from ._se3 import skew as skew
from ._se3 import transform_points as transform_points
