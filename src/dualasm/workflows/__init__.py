"""What a user does, as library functions with typed options and results: open a task, plan a
product (other orders retried, the physics judge applied), verify a plan in physics, infer a task
from meshes in assembled pose. The command line calls these; so can a script."""

from ._infer import Checked as Checked
from ._infer import InferOptions as InferOptions
from ._infer import Inferred as Inferred
from ._infer import check_product as check_product
from ._infer import infer_task as infer_task
from ._plan import OrderTried as OrderTried
from ._plan import PlanOutcome as PlanOutcome
from ._plan import plan_product as plan_product
from ._tasks import open_task as open_task
from ._tasks import with_threshold as with_threshold
from ._verify import verify_plan as verify_plan
from ._verify import write_verdict as write_verdict
