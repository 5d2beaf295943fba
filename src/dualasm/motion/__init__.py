"""Motion planning: RRT-Connect with injected checks, smoothing, straight-line moves, timing
(to rest at every stretch, or time-optimal along the whole path)."""

from ._checks import ArmCheck as ArmCheck
from ._linear import LineConfig as LineConfig
from ._linear import cartesian_line as cartesian_line
from ._linear import linear_move as linear_move
from ._ompl import PLANNERS as PLANNERS
from ._ompl import ompl_has as ompl_has
from ._ompl import ompl_plan as ompl_plan
from ._rrt import PathResult as PathResult
from ._rrt import RrtConfig as RrtConfig
from ._rrt import RrtStats as RrtStats
from ._rrt import edge_states as edge_states
from ._rrt import rrt_connect as rrt_connect
from ._smooth import SmoothConfig as SmoothConfig
from ._smooth import path_length as path_length
from ._smooth import shortcut as shortcut
from ._timing import densify as densify
from ._timing import time_path as time_path
from ._topp import time_optimal as time_optimal
