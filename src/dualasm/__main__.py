"""``python -m dualasm``: the same command line as ``dualasm``."""

import sys

from .cli import main

sys.exit(main())
