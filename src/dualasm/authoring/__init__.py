"""Task authoring (``dualasm init``): where each arm reaches the table, start poses laid out in
that reach, and the task file written from a product's meshes, blocking graph and order."""

from ._reach import Headroom as Headroom
from ._reach import ReachMap as ReachMap
from ._task import InitTask as InitTask
from ._task import TaskHeader as TaskHeader
from ._task import decomposition_note as decomposition_note
from ._task import early_decomposition as early_decomposition
from ._task import part_names as part_names
from ._task import reach_layout as reach_layout
from ._task import task_text as task_text
from ._task import write_init as write_init
