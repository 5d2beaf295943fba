"""From meshes in assembled pose to what a task needs: contacts, the directional blocking graph,
the free directions of a part in a sub-assembly, removal directions and an assembly order."""

from ._blocking import BlockingGraph as BlockingGraph
from ._blocking import blocking_graph as blocking_graph
from ._blocking import candidate_directions as candidate_directions
from ._blocking import contacts as contacts
from ._blocking import keep_graph as keep_graph
from ._fit import Overlap as Overlap
from ._fit import piece_overlaps as piece_overlaps
from ._order import AssemblyOrder as AssemblyOrder
from ._order import OrderStep as OrderStep
from ._order import assembly_orders as assembly_orders
from ._order import default_base as default_base
from ._order import gravity_margin as gravity_margin
from ._product import UNITS as UNITS
from ._product import Product as Product
from ._product import guess_units as guess_units
from ._product import mesh_files as mesh_files
from ._product import read_product as read_product
from ._refit import fitted_pieces as fitted_pieces
from ._reorder import in_order as in_order
from ._reorder import insert_distance as insert_distance
from ._reorder import other_orders as other_orders
from ._reorder import task_product as task_product
from ._reorder import with_free_cones as with_free_cones
from ._reorder import with_inferred_removals as with_inferred_removals
from ._seating import describe_directions as describe_directions
from ._seating import seating_margin as seating_margin
from ._seating import unseatable as unseatable
