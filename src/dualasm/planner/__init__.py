"""The assembly planner: poses, grasps and configurations per step, then the motions."""

from ._config import PlanConfig as PlanConfig
from ._config import RegraspConfig as RegraspConfig
from ._config import SelectConfig as SelectConfig
from ._config import SequenceConfig as SequenceConfig
from ._context import Setting as Setting
from ._context import StepContext as StepContext
from ._ikcache import IkCache as IkCache
from ._insertion import clear_of_hold as clear_of_hold
from ._insertion import clear_of_insertions as clear_of_insertions
from ._insertion import insertion_poses as insertion_poses
from ._plan import Judge as Judge
from ._plan import plan_task as plan_task
from ._regrasp import Hop as Hop
from ._regrasp import plan_regrasps as plan_regrasps
from ._select import Chosen as Chosen
from ._select import Exclusions as Exclusions
from ._select import StepChoice as StepChoice
from ._select import select_all as select_all
from ._select import select_step as select_step
from ._stages import grasp_candidates as grasp_candidates
from ._start import check_clear_of_robot as check_clear_of_robot
from ._start import start_rotations as start_rotations
from ._state import Motion as Motion
from ._state import WorldState as WorldState
