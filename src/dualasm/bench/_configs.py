"""What each ``dualasm bench`` run can be told: one frozen config per benchmark, whose docstring
is its description and whose fields are its flags (with their units)."""

from __future__ import annotations

from dataclasses import dataclass, fields

from ..config import check_fields, config_error


def _whole(config, least: int = 1, *, names: tuple[str, ...] = ()) -> None:
    """Every int field (or those ``names``) a whole number >= ``least`` (seeds: >= 0)."""
    for f in fields(config):
        value = getattr(config, f.name)
        if isinstance(value, int) and not isinstance(value, bool) and (not names or f.name in names):
            low = 0 if f.name == "seed" else least
            if value < low:
                raise config_error(f.name, value, f"a whole number >= {low}")


@dataclass(frozen=True)
class FkBench:
    """Configurations/s of dualasm's batched FK (every link's world pose) against a pinocchio
    loop producing the same output, on the same URDF."""

    robot: str = "nextage"
    """Built-in robot or robot config file."""
    configs: int = 10_000
    """Configurations per batch."""
    runs: int = 7
    """Timed runs; the median is reported."""
    seed: int = 0
    """Seed of the random configurations."""

    def __post_init__(self) -> None:
        _whole(self)


@dataclass(frozen=True)
class IkBench:
    """IK solves/s and success rate on reachable targets (forward kinematics of random in-limit
    configurations) of both arms; tolerances 1 mm, 0.01 rad."""

    robot: str = "nextage"
    """Built-in robot or robot config file."""
    targets: int = 1000
    """Targets per arm."""
    reference_targets: int = 200
    """Targets per arm for the (slow) pinocchio loop."""
    runs: int = 5
    """Timed runs; the median is reported."""
    seed: int = 0
    """Seed of the targets and restarts."""

    def __post_init__(self) -> None:
        _whole(self)


@dataclass(frozen=True)
class CdBench:
    """Configurations/s of the fast checker (spheres and convex pieces) against coal on the URDF
    geometry and part meshes, on a built-in task scene (table, parts at their start poses, a part
    in each hand); false negatives must be 0."""

    robot: str = "nextage"
    """Built-in robot or robot config file."""
    task: str = "rings"
    """Built-in task or task file for the scene."""
    configs: int = 10_000
    """Configurations for the fast check."""
    exact_configs: int = 2000
    """Configurations for coal's (slow) check."""
    runs: int = 7
    """Timed runs of the fast check; the median is reported."""
    seed: int = 0
    """Seed of the configurations and grips."""

    def __post_init__(self) -> None:
        _whole(self)


@dataclass(frozen=True)
class GraspsBench:
    """Synthesis time per part; hand poses checked per second, vectorised vs a per-pose coal
    loop, near contact; the time to check a task's whole G-A space (all grasps at the start poses
    and at every assembly pose)."""

    task: str = "rings"
    """Built-in task or task file."""
    exact_poses: int = 3000
    """Hand poses for coal's loop."""
    runs: int = 5
    """Timed runs; the median is reported."""
    seed: int = 0
    """Seed of the poses."""

    def __post_init__(self) -> None:
        _whole(self)


@dataclass(frozen=True)
class RrtBench:
    """The holding arm carries a task's base with its first part placed, between random
    configurations that keep that part seated; our RRT-Connect and OMPL's use the same state
    check and edge resolution. Success rate, median and 90th-percentile time."""

    tasks: str = "rings,blocks"
    """Comma-separated built-in tasks."""
    queries: int = 20
    """Start/goal pairs per setting."""
    time_limit: float = 2.0
    """Per query [s]."""
    seed: int = 0
    """Seed of the queries and planners."""

    def __post_init__(self) -> None:
        _whole(self)
        check_fields(self, positive=("time_limit",))


@dataclass(frozen=True)
class PlanBench:
    """Plan each task once per seed (after an untimed warm-up): solved plans, median and
    90th-percentile wall time [s], and the median time per process for the first step and the
    later ones. The planner's own flags apply to every plan."""

    tasks: str = "rings,blocks"
    """Comma-separated tasks."""
    seeds: str = "0-9"
    """Seeds, as 0-9 or 0,3,5."""
    check: bool = False
    """Re-check every solved plan with the exact checker (slower)."""
    commands: int = 0
    """Also run the whole `dualasm plan TASK` command (first seed, default flags) this many times
    per task, each in a process of its own with the user's caches: its wall time [s], imports
    and writing the bundle included."""
    cold: int = 0
    """Also run it this many times per task with empty caches (numba's compiled kernels and
    dualasm's), as the first plan after installing: its planning and command time [s]."""

    def __post_init__(self) -> None:
        check_fields(self, non_negative=("commands", "cold"))


@dataclass(frozen=True)
class ScaleBench:
    """Plan synthetic tasks of growing size (hub-K: K rings on the branches of a hub, K = 2..5;
    plate-N: N blocks on a tray) and the Fabrica built-ins, once per seed, each in a process of
    its own: solved plans, median and 90th-percentile plan time [s] (the planner's, without
    imports), poses and grasp pairs tried, and peak resident memory [MiB], to the terminal and to
    OUT/scale.md, OUT/scale.csv and (with matplotlib) OUT/scale.png."""

    tasks: str | None = None
    """Comma-separated hub-K, plate-N, built-in tasks or task files (default: hub-2..hub-5,
    plate-2..plate-10 in steps of 2, the four Fabrica tasks, crossbar)."""
    seeds: str = "0-2"
    """Seeds, as 0-2 or 0,3,5."""
    out: str = "bench-results"
    """Folder for the tables."""
    quick: bool = False
    """hub-2 and plate-2 at seed 0: to check the outputs."""


@dataclass(frozen=True)
class DecomposeBench:
    """Convex decomposition of the built-in fabrica-* tasks' meshes (what `dualasm init`
    decomposes from the Fabrica folders), each run from an empty process memory: a first run with
    an empty cache folder (shipped pieces read), the same without the shipped pieces (as for
    meshes the package does not know: CoACD, one process per core), and a later run reading the
    cache folder [s]."""

    assemblies: str | None = None
    """Comma-separated fabrica-* tasks (default: all four)."""
    known_only: bool = False
    """Skip the run without shipped pieces (about 80 s on 2 cores for all four)."""


@dataclass(frozen=True)
class PaperBench:
    """The experiments of the paper's section VI on rings (Set 1) and blocks (Set 2): time per
    stage (Table 2), the two selection orders (3), grasp counts x assembly positions (4),
    orientation sets with an exhaustive discovery rate (5), time per process (6), each beside the
    paper's figures, with the paper's inconsistencies named. Every plan is a cell of a sweep run
    in local processes (--workers) or on a Ray cluster (--ray); finished cells are kept in
    OUT/paper-cells.jsonl, so a sweep run again does only the cells it lacks. Writes OUT/paper.md,
    OUT/paper.csv and OUT/paper-*.png. On 2 cores, --runs 3 --workers 2 took 10 minutes (1098
    plans); the defaults take about an hour; --quick about a minute and a half."""

    runs: int = 10
    """Seeds per setting (10, as the paper)."""
    quick: bool = False
    """One seed, two grasp densities, two position counts, trial 3, two orientation sets at one
    position: to check the outputs."""
    out: str = "bench-results"
    """Folder for the tables."""
    workers: int = 1
    """Local processes planning at once (1: each plan has the machine to itself)."""
    ray: str | None = None
    """Run the cells on the Ray cluster at this address (host:port, auto: the one running here,
    or local: a new one on this machine) instead of in local processes; needs pip install
    'dualasm[ray]'."""
    restart: bool = False
    """Forget the finished cells in OUT and run every one again."""

    def __post_init__(self) -> None:
        _whole(self)


@dataclass(frozen=True)
class PeersBench:
    """In one run, the same work by dualasm and by its peers on the same inputs: forward
    kinematics and IK against pinocchio loops, the fast collision check against coal's exact one
    per configuration, RRT-Connect against OMPL's RRTConnect and BiTRRT (where the installed OMPL
    has it) on held-part queries with and without the gravity constraint. Each measurement is
    repeated (--repeats, seeds counting up); medians, spreads and ratios, with the machine and
    versions, go to the terminal and to OUT/peers.md and OUT/peers.csv. Needs pinocchio: pip
    install 'dualasm[bench]'."""

    out: str = "bench-results"
    """Folder for the tables."""
    repeats: int = 3
    """Repeats of every measurement."""
    quick: bool = False
    """Small sizes: a minute, to check the outputs."""
    robot: str = "nextage"
    """Built-in robot or robot config file."""
    seed: int = 0
    """Seed of the first repeat."""

    def __post_init__(self) -> None:
        _whole(self)


@dataclass(frozen=True)
class VerifyBench:
    """Plan each task once per seed and replay it in MuJoCo (as `dualasm verify`, default
    settings): the verdict, the worst drift of a placed part [mm], the replay's wall time and its
    simulated seconds per wall second. --controls also plans every seed without the gravity
    constraint: those replays should lose parts."""

    tasks: str = "rings,blocks"
    """Comma-separated tasks."""
    seeds: str = "0-9"
    """Seeds, as 0-9 or 0,3,5."""
    controls: bool = False
    """Also plan without gravity (negative controls)."""


@dataclass(frozen=True)
class ViewBench:
    """Serves a bundle (or a task planned first) in this process, loads the page in headless
    Chromium (software WebGL), plays the plan and counts the scene updates the server sends and
    the frames the page draws (requestAnimationFrame) per second."""

    task: str = "blocks"
    """Built-in task or task file to plan."""
    bundle: str | None = None
    """A bundle to play instead of planning --task."""
    seed: int = 0
    """Seed of the plan."""
    seconds: float = 10.0
    """Time to play [s]."""
    speed: float = 1.0
    """Plan time per real time [x]."""
    browser: str = "/usr/bin/chromium"
    """Chromium's executable."""

    def __post_init__(self) -> None:
        _whole(self)
        check_fields(self, positive=("seconds", "speed"))


@dataclass(frozen=True)
class DatasetBench:
    """Real CAD as it comes: each subfolder of --folder one assembly (one mesh per part, in
    assembled pose, nothing else), taken through `dualasm init`, `plan` (seed --seed), `check`
    and `verify`, each command a process of its own, as a user runs them: the parts, init and
    plan seconds (wall, the command's own), the peak resident memory [MiB] of the worst command,
    solved, check ok, seats kept / judged / placed, and the first failure (command and its last
    line); to the terminal and to --out (Markdown). An assembly's commands stop after
    --timeout [s] each."""

    folder: str = ""
    """A folder of assemblies (each subfolder one)."""
    out: str | None = None
    """A Markdown file for the table (default: none)."""
    seed: int = 0
    """Seed of the plans."""
    timeout: float = 900.0
    """Seconds a command may take before it is stopped (a failure in the table)."""
    only: str | None = None
    """Comma-separated subfolder names (default: every one)."""
    cold: bool = False
    """Run each assembly's commands with an empty cache of their own, as on a user's first run
    (every part decomposed, every blocking graph swept); default: the user's cache."""
    workers: int = 1
    """Assemblies run at once in local processes (1: each has the machine to itself, so that its
    seconds are its own)."""
    ray: str | None = None
    """Run the assemblies as tasks on the Ray cluster at this address (host:port, auto: the one
    running here, or local: a new one on this machine; each node must see --folder at the same
    path) instead of one after the other; needs pip install 'dualasm[ray]'."""

    def __post_init__(self) -> None:
        _whole(self, names=("seed", "workers"))
        check_fields(self, positive=("timeout", "workers"))
