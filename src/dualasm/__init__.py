"""dualasm: dual-arm robotic assembly planning that respects gravity."""

from .errors import DualasmError as DualasmError

__version__ = "0.1.0"
__all__ = ["DualasmError", "__version__"]
