"""The assembly planner: choosing poses, grasps and configurations per step."""

from ._select import StepChoice as StepChoice
from ._select import select_all as select_all
from ._select import select_step as select_step
