"""The assembly space: positions × orientations, filtered by gravity."""

from ._assembly import AssemblySpace as AssemblySpace
from ._assembly import SpaceConfig as SpaceConfig
from ._assembly import assembled_centre as assembled_centre
from ._assembly import halton as halton
from ._assembly import positions as positions
from ._ga import GASpace as GASpace
from ._ga import part_grasp_config as part_grasp_config
from ._ga import table_slab as table_slab
