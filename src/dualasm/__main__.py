"""``python -m dualasm``: the same command line as ``dualasm``."""

import sys

from .cli import main

if __name__ == "__main__":
    sys.exit(main())
