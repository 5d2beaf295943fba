"""Tasks: the TOML task file, its validation, and the built-in tasks."""

from ..toml_reader import Reader as Reader
from ._checks import check_on_table as check_on_table
from ._edit import with_step_thresholds as with_step_thresholds
from ._edit import write_step_thresholds as write_step_thresholds
from ._load import builtin_tasks as builtin_tasks
from ._load import load_task as load_task
from ._load import parse_task as parse_task
from ._load import resolve_task as resolve_task
from ._model import Seated as Seated
from ._model import Step as Step
from ._model import Task as Task
from ._model import TaskPart as TaskPart
from ._model import gravity_rows as gravity_rows
