"""The gravity constraint on a held sub-assembly."""

from ._constraint import FELT_WINDOW_S as FELT_WINDOW_S
from ._constraint import GRAVITY as GRAVITY
from ._constraint import felt_gravity as felt_gravity
from ._constraint import gravity_ok as gravity_ok
from ._constraint import removal_angles as removal_angles
from ._constraint import sliding_threshold_deg as sliding_threshold_deg
from ._held import HeldGravity as HeldGravity
from ._table import table_blocks as table_blocks
