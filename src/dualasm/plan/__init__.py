"""The plan bundle (DESIGN §7): write, read, validate against the schema, re-check on its own."""

from ._bundle import Bundle as Bundle
from ._bundle import BundleSegment as BundleSegment
from ._bundle import bundle_of as bundle_of
from ._bundle import plan_json as plan_json
from ._bundle import read_bundle as read_bundle
from ._bundle import write_bundle as write_bundle
from ._check import CHECKS as CHECKS
from ._check import MAX_JOINT_STEP as MAX_JOINT_STEP
from ._check import CheckReport as CheckReport
from ._check import Finding as Finding
from ._check import check_bundle as check_bundle
from ._output import check_out_folder as check_out_folder
from ._output import is_bundle as is_bundle
from ._output import task_inputs as task_inputs
from ._schema import FORMAT as FORMAT
from ._schema import SCHEMA as SCHEMA
from ._schema import validate as validate
