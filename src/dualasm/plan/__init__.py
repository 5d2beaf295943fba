"""The plan (DESIGN §7): its data model, the bundle that holds it on disk (write, read, validate)
and the re-check of a plan on its own. Knows nothing of how a plan is found."""

from ._bundle import read_bundle as read_bundle
from ._bundle import write_bundle as write_bundle
from ._check import CHECKS as CHECKS
from ._check import CheckReport as CheckReport
from ._check import Finding as Finding
from ._check import check_plan as check_plan
from ._json import plan_json as plan_json
from ._model import MAX_JOINT_STEP as MAX_JOINT_STEP
from ._model import Carried as Carried
from ._model import Contact as Contact
from ._model import Gravity as Gravity
from ._model import Kind as Kind
from ._model import LooseParts as LooseParts
from ._model import Plan as Plan
from ._model import PlanPart as PlanPart
from ._model import PlanStep as PlanStep
from ._model import Segment as Segment
from ._model import Status as Status
from ._model import plan_parts as plan_parts
from ._output import check_out_folder as check_out_folder
from ._output import is_bundle as is_bundle
from ._output import task_inputs as task_inputs
from ._schema import FORMAT as FORMAT
from ._schema import SCHEMA as SCHEMA
from ._schema import validate as validate
from ._stats import PROCESSES as PROCESSES
from ._stats import PlanCounts as PlanCounts
from ._stats import PlanStats as PlanStats
from ._stats import StepCounts as StepCounts
