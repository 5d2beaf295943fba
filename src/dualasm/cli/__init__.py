"""The ``dualasm`` command (a leaf): one small module per command group, each parsing its flags,
calling a workflow and printing what came of it."""

from ._main import build_parser as build_parser
from ._main import entry as entry
from ._main import main as main
