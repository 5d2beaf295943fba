"""``python -m dualasm.cli``: the same command line as ``dualasm``."""

from . import entry

if __name__ == "__main__":
    entry()
