"""The packages' layering (DESIGN §2), read from the source: no import runs back up, the core
imports no leaf, the leaves none of each other, and no package reaches into another's private
modules."""

import ast
from pathlib import Path

import dualasm

SRC = Path(dualasm.__file__).parent
#: Top to bottom: a package imports only the ones before it (the plain modules are shared helpers).
LAYERS = (
    "geometry parts task precedence robot collision authoring grasps placements gravity space motion "
    "plan planner sim viz export workflows bench cli"
).split()
LEAVES = {"sim", "viz", "export"}
HELPERS = {"errors", "files", "cache", "toml_reader", "config", "extras", "lazy", "threads", "warmup"}


def _imports():
    """(importing package, imported package, imported module path, file) for every relative import."""
    for f in SRC.rglob("*.py"):
        parts = f.relative_to(SRC).with_suffix("").parts
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom) and node.level:
                base = list(parts[:-1])[: len(parts) - node.level]
                target = base + (node.module.split(".") if node.module else [])
                names = target or [a.name for a in node.names]
                if names and names[0] != parts[0]:
                    yield parts[0], names[0], target, f


def test_no_package_imports_one_below_it():
    rank = {name: k for k, name in enumerate(LAYERS)}
    wrong = [
        (src, dst, f.name)
        for src, dst, _, f in _imports()
        if src in rank and dst in rank and rank[dst] > rank[src]
    ]
    assert not wrong, wrong


def test_the_core_imports_no_leaf_and_the_leaves_not_each_other():
    core = set(LAYERS[: LAYERS.index("sim")]) | HELPERS - {"warmup"}
    wrong = [
        (src, dst, f.name)
        for src, dst, _, f in _imports()
        if dst in LEAVES and (src in core or src in LEAVES)
    ]
    assert not wrong, wrong


def test_no_package_imports_another_ones_private_module():
    wrong = [
        (src, ".".join(target), f.name)
        for src, _, target, f in _imports()
        if len(target) > 1 and target[1].startswith("_")
    ]
    assert not wrong, wrong


def test_every_package_is_in_a_layer():
    packages = {p.name for p in SRC.iterdir() if (p / "__init__.py").is_file() and p.name != "data"}
    assert packages <= set(LAYERS), packages - set(LAYERS)
