"""``python -m dualasm``: the same command line as ``dualasm``."""

from .cli import entry

if __name__ == "__main__":
    entry()
