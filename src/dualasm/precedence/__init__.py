"""From meshes in assembled pose to what a task needs: contacts, the directional blocking graph,
the free directions of a part in a sub-assembly, removal directions and an assembly order."""

from ._blocking import BlockingGraph as BlockingGraph
from ._blocking import blocking_graph as blocking_graph
from ._blocking import candidate_directions as candidate_directions
from ._blocking import contacts as contacts
from ._product import UNITS as UNITS
from ._product import Product as Product
from ._product import guess_units as guess_units
from ._product import read_product as read_product
