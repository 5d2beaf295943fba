"""Collision checking: the fast sphere checker and coal's exact reference."""

from ._exact import ExactChecker as ExactChecker
from ._exact import exact_hands_free as exact_hands_free
from ._fast import FastChecker as FastChecker
from ._fast import compile_kernels as compile_kernels
from ._fast import gripper_links as gripper_links
from ._fast import hand_links as hand_links
from ._fast import interpolate as interpolate
from ._fast import kernel_cached as kernel_cached
from ._geometry import link_shapes as link_shapes
from ._hand import ConvexSet as ConvexSet
from ._hand import gripper_boxes as gripper_boxes
from ._hand import hands_free as hands_free
from ._model import SphereModel as SphereModel
from ._world import Attachment as Attachment
from ._world import Obstacle as Obstacle
from ._world import box_piece as box_piece
from ._world import moved as moved
