"""Benchmarks (a leaf: imports the core, never imported by it)."""

from ._cli import add_bench_parser as add_bench_parser
from ._cli import run_bench as run_bench
