"""One convex decomposition in its own process (CoACD cannot run in two threads at once):
``python -m dualasm.parts._coacd_worker IN.npz OUT.npz THRESHOLD``, IN holding ``vertices``
and ``faces``, OUT the pieces as :func:`dualasm.parts.save_pieces` writes them."""

import sys
from pathlib import Path

import numpy as np
import trimesh

from ._mesh import _coacd, save_pieces


def main(argv: list[str]) -> int:
    source, target, threshold = Path(argv[0]), Path(argv[1]), float(argv[2])
    with np.load(source, allow_pickle=False) as data:
        mesh = trimesh.Trimesh(data["vertices"], data["faces"], process=False)
    save_pieces(target, _coacd(mesh, threshold))
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
