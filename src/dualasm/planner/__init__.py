"""The assembly planner: poses, grasps and configurations per step, then the motions."""

from ._plan import Plan as Plan
from ._plan import PlanConfig as PlanConfig
from ._plan import plan_task as plan_task
from ._select import Exclusions as Exclusions
from ._select import StepChoice as StepChoice
from ._select import select_all as select_all
from ._select import select_step as select_step
