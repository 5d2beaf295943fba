"""Benchmarks (a leaf: imports the core, never imported by it): one runner per benchmark, each
told by its config (:mod:`._configs`), returning what it measured.

The runners load on first use, so that building the command line (which reads the configs)
stays quick."""

from __future__ import annotations

from typing import TYPE_CHECKING

from ..lazy import lazy_getattr
from ._configs import CdBench as CdBench
from ._configs import DatasetBench as DatasetBench
from ._configs import DecomposeBench as DecomposeBench
from ._configs import FkBench as FkBench
from ._configs import GraspsBench as GraspsBench
from ._configs import IkBench as IkBench
from ._configs import PaperBench as PaperBench
from ._configs import PeersBench as PeersBench
from ._configs import PlanBench as PlanBench
from ._configs import RrtBench as RrtBench
from ._configs import ScaleBench as ScaleBench
from ._configs import VerifyBench as VerifyBench
from ._configs import ViewBench as ViewBench

if TYPE_CHECKING:
    from ._cd import bench_cd as bench_cd
    from ._dataset import DatasetRow as DatasetRow
    from ._dataset import bench_dataset as bench_dataset
    from ._dataset import dataset_table as dataset_table
    from ._decompose import DECOMPOSE_ASSEMBLIES as DECOMPOSE_ASSEMBLIES
    from ._decompose import bench_decompose as bench_decompose
    from ._decompose import check_decompose_names as check_decompose_names
    from ._fk import bench_fk as bench_fk
    from ._grasps import bench_grasps as bench_grasps
    from ._ik import bench_ik as bench_ik
    from ._machine import machine_report as machine_report
    from ._paper import PaperCells as PaperCells
    from ._paper import PaperSizes as PaperSizes
    from ._paper_tables import write_paper as write_paper
    from ._peers import bench_peers as bench_peers
    from ._peers import number as number
    from ._peers import write_peers as write_peers
    from ._plan import bench_plan as bench_plan
    from ._plan import time_commands as time_commands
    from ._rrt import bench_rrt as bench_rrt
    from ._scale import SCALE_DEFAULT_TASKS as SCALE_DEFAULT_TASKS
    from ._scale import SCALE_QUICK_TASKS as SCALE_QUICK_TASKS
    from ._scale import bench_scale as bench_scale
    from ._scale import check_scale_names as check_scale_names
    from ._scale import summarise_scale as summarise_scale
    from ._scale import write_scale as write_scale
    from ._sweep import Results as Results
    from ._sweep import run_sweep as run_sweep
    from ._sweep import threads_per_worker as threads_per_worker
    from ._verify import bench_verify as bench_verify
    from ._view import bench_view as bench_view

#: Public name -> the module that defines it.
_WHERE = {
    "bench_cd": "_cd",
    "DatasetRow": "_dataset",
    "bench_dataset": "_dataset",
    "dataset_table": "_dataset",
    "DECOMPOSE_ASSEMBLIES": "_decompose",
    "bench_decompose": "_decompose",
    "check_decompose_names": "_decompose",
    "bench_fk": "_fk",
    "bench_grasps": "_grasps",
    "bench_ik": "_ik",
    "machine_report": "_machine",
    "PaperCells": "_paper",
    "PaperSizes": "_paper",
    "write_paper": "_paper_tables",
    "bench_peers": "_peers",
    "number": "_peers",
    "write_peers": "_peers",
    "bench_plan": "_plan",
    "time_commands": "_plan",
    "bench_rrt": "_rrt",
    "SCALE_DEFAULT_TASKS": "_scale",
    "SCALE_QUICK_TASKS": "_scale",
    "bench_scale": "_scale",
    "check_scale_names": "_scale",
    "summarise_scale": "_scale",
    "write_scale": "_scale",
    "Results": "_sweep",
    "run_sweep": "_sweep",
    "threads_per_worker": "_sweep",
    "bench_verify": "_verify",
    "bench_view": "_view",
}


__getattr__ = lazy_getattr(__name__, _WHERE)
