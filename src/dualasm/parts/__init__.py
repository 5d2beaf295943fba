"""Parts: meshes, convex pieces, mass properties; procedural builders; mesh import."""

from ._builders import BUILDERS as BUILDERS
from ._builders import build as build
from ._interference import MAX_FIT_M as MAX_FIT_M
from ._interference import Interference as Interference
from ._interference import check_fit as check_fit
from ._interference import interference as interference
from ._mesh import MESH_SUFFIXES as MESH_SUFFIXES
from ._mesh import Decomposition as Decomposition
from ._mesh import Mended as Mended
from ._mesh import decompose as decompose
from ._mesh import decompose_all as decompose_all
from ._mesh import forget_pieces as forget_pieces
from ._mesh import load_mesh as load_mesh
from ._mesh import mend as mend
from ._mesh import save_pieces as save_pieces
from ._part import DEFAULT_DENSITY as DEFAULT_DENSITY
from ._part import Part as Part
from ._part import read_part_mesh as read_part_mesh
from ._part import read_pieces as read_pieces
from ._spheres import cover_cylinder as cover_cylinder
from ._spheres import cover_with_spheres as cover_with_spheres
from ._stability import RestingFaces as RestingFaces
from ._stability import resting_faces as resting_faces
