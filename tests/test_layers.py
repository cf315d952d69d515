"""The layers stay visible: each part of the package imports only what lies below it.

From the bottom (docs/architecture.md draws it):

    leaves: errors, checks, anatomy, defaults, commandline, lazy, extras, docpages, stopsignals,
            version:
            they import no layer, every layer may import them
    loihi        the chip
    cpg          the controller (the chip)          robot   the body (nothing above the leaves)
    faults       fault specs and schedule (the chip, lazily)
    measures     what a walk measured (the controller's period rule and tick)
    loop         the one closed loop (controller, body, faults, measures)
    ros          ROS nodes (the loop and below; never an experiment)
    ros2         ROS 2 nodes, beside ros (ros's transport-free parts, the loop and below)
    experiments  one module per command (everything below, ros included)
    cli          the command line: the only importer of experiments' registries;
                 nothing imports it but ``python -m astrocpg``

The front door (``astrocpg/__init__.py``) may import any layer but the CLI.
"""

from __future__ import annotations

import ast
from pathlib import Path

import pytest

SRC = Path(__file__).resolve().parents[1] / "src" / "astrocpg"
LEAVES = {"errors", "checks", "anatomy", "defaults", "commandline", "extras", "lazy", "docpages", "stopsignals",
          "version"}
_CHIP = {"loihi"}
_BELOW_LOOP = {"loihi", "cpg", "robot", "faults", "measures"}
#: part -> the parts of the package it may import (besides itself and the leaves).
ALLOWED = {
    "errors": set(),
    "checks": {"errors"},
    "anatomy": set(),
    "defaults": set(),
    "commandline": {"checks", "errors"},
    "extras": {"errors"},
    "lazy": set(),
    "docpages": set(),
    "stopsignals": set(),
    "version": set(),
    "loihi": set(),
    "cpg": _CHIP,
    "robot": set(),
    "faults": _CHIP,
    "measures": {"loihi", "cpg", "robot"},
    "loop": _BELOW_LOOP,
    "ros": _BELOW_LOOP | {"loop"},
    # ROS 2 sits beside ROS 1: it reuses ros/'s transport-free parts, never experiments or the CLI.
    "ros2": _BELOW_LOOP | {"loop", "ros"},
    "experiments": _BELOW_LOOP | {"loop", "ros", "ros2"},
    "cli": _BELOW_LOOP | {"loop", "ros", "ros2", "experiments"},
    "__init__": _BELOW_LOOP | {"loop", "ros", "experiments"},
    "__main__": {"cli"},
}


def project_imports(path: Path) -> set[str]:
    """Top-level astrocpg subpackages that ``path`` imports."""
    return imports_of(path.read_text(), path.relative_to(SRC).parts)


def imports_of(text: str, pkg_parts: tuple[str, ...]) -> set[str]:
    """Top-level astrocpg subpackages that a module at ``pkg_parts`` (its path under the
    package) with source ``text`` imports."""
    out: set[str] = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.ImportFrom):
            if node.level:  # relative: resolve against the file's package
                base = list(pkg_parts[:-1])[: len(pkg_parts) - node.level]
                mod = base + (node.module.split(".") if node.module else [])
                if mod:
                    out.add(mod[0])
                else:  # "from .. import x": x is a top-level module
                    out.update(a.name.split(".")[0] for a in node.names)
            elif node.module and node.module.split(".")[0] == "astrocpg":
                parts = node.module.split(".")
                out.add(parts[1] if len(parts) > 1 else node.names[0].name)
        elif isinstance(node, ast.Import):
            for a in node.names:
                parts = a.name.split(".")
                if parts[0] == "astrocpg" and len(parts) > 1:
                    out.add(parts[1])
    return {m.removesuffix(".py") for m in out}


@pytest.mark.parametrize("layer", sorted(ALLOWED))
def test_layer_imports_only_what_lies_below(layer):
    files = [SRC / f"{layer}.py"] if (SRC / f"{layer}.py").exists() else sorted((SRC / layer).rglob("*.py"))
    assert files
    allowed = ALLOWED[layer] | {layer} | (LEAVES if layer not in LEAVES else set())
    for f in files:
        bad = project_imports(f) - allowed
        assert not bad, f"{f.relative_to(SRC)} imports {sorted(bad)}"


def _files(part: str) -> list[Path]:
    return [SRC / f"{part}.py"] if (SRC / f"{part}.py").exists() else sorted((SRC / part).rglob("*.py"))


def test_every_module_has_a_layer():
    """A new module or package must be given its place (and so its imports) here."""
    parts = {p.relative_to(SRC).parts[0].removesuffix(".py") for p in SRC.rglob("*.py")}
    assert parts == set(ALLOWED), sorted(parts ^ set(ALLOWED))


def test_nothing_imports_the_cli():
    users = [f.relative_to(SRC) for f in SRC.rglob("*.py") if "cli" in project_imports(f)
             and f.relative_to(SRC).parts[0] not in ("__main__.py", "cli.py")]
    assert not users, f"{users} import astrocpg.cli"


def test_ros_imports_no_experiment():
    for f in _files("ros"):
        assert "experiments" not in project_imports(f), f"{f.relative_to(SRC)} imports an experiment"


def test_the_checker_sees_a_wrong_import():
    """The rule can fail: a chip module that imported the loop and the CLI would be caught."""
    text = "from ..loop import run_walk\nfrom astrocpg.cli import main\nfrom . import kernel\n"
    assert imports_of(text, ("loihi", "probe.py")) - ALLOWED["loihi"] - {"loihi"} == {"loop", "cli"}


def test_only_the_loop_advances_the_body():
    """The one closed loop: no module of the package but the loop steps the body's physics
    (the body's own methods aside), and no other module runs the chip tick by tick for a body."""
    offenders = []
    for f in SRC.rglob("*.py"):
        rel = f.relative_to(SRC)
        if rel.parts[0] in ("loop", "robot"):
            continue
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.Attribute) and node.attr == "advance":
                offenders.append(str(rel))
    assert not offenders, offenders


def module_graph() -> dict[str, set[str]]:
    """Module -> the package's modules it imports (at module level or inside a function: a lazy
    import ties two modules as much as an eager one), e.g. ``cpg.reflexes`` -> ``cpg.controller``."""
    mods = {".".join(f.relative_to(SRC).with_suffix("").parts).removesuffix(".__init__"): f for f in SRC.rglob("*.py")}
    graph: dict[str, set[str]] = {}
    for name, f in mods.items():
        pkg = name.split(".") if f.name == "__init__.py" else name.split(".")[:-1]
        out: set[str] = set()
        for node in ast.walk(ast.parse(f.read_text())):
            if isinstance(node, ast.ImportFrom):
                if node.level:  # relative: against the module's package
                    target = ".".join(pkg[: len(pkg) - node.level + 1] + (node.module.split(".") if node.module else []))
                elif node.module and node.module.split(".")[0] == "astrocpg":
                    target = ".".join(node.module.split(".")[1:])
                else:
                    continue
                for a in node.names:  # "from . import kernel" names a module, "from .kernel import f" a name in one
                    sub = f"{target}.{a.name}" if target else a.name
                    out.add(sub if sub in mods else target)
            elif isinstance(node, ast.Import):
                out.update(a.name.removeprefix("astrocpg.") for a in node.names if a.name.startswith("astrocpg."))
        graph[name] = {m for m in out if m in mods and m != name}
    return graph


def import_circles(graph: dict[str, set[str]]) -> list[list[str]]:
    """The strongly connected groups of more than one module (Tarjan's algorithm)."""
    index: dict[str, int] = {}
    low: dict[str, int] = {}
    stack: list[str] = []
    on: set[str] = set()
    out: list[list[str]] = []

    def visit(v: str) -> None:
        index[v] = low[v] = len(index)
        stack.append(v)
        on.add(v)
        for w in graph[v]:
            if w not in index:
                visit(w)
                low[v] = min(low[v], low[w])
            elif w in on:
                low[v] = min(low[v], index[w])
        if low[v] == index[v]:
            group = []
            while True:
                w = stack.pop()
                on.discard(w)
                group.append(w)
                if w == v:
                    break
            if len(group) > 1:
                out.append(sorted(group))

    for v in sorted(graph):
        if v not in index:
            visit(v)
    return out


def test_no_import_circles_between_modules():
    """Each module can be read after the ones it imports: no two modules of a package import each
    other, directly or round a ring, not even through a function-level import. A package's
    ``__init__`` that re-exports its modules is left out (its modules never import it back)."""
    graph = {m: {d for d in deps if not _is_package(d)} for m, deps in module_graph().items() if not _is_package(m)}
    assert import_circles(graph) == []


def _is_package(name: str) -> bool:
    return (SRC.joinpath(*name.split(".")) / "__init__.py").exists() or name == ""


def test_the_circle_finder_sees_a_ring():
    assert import_circles({"a": {"b"}, "b": {"c"}, "c": {"a"}, "d": {"a"}}) == [["a", "b", "c"]]


#: The modules of ``ros`` that either ROS version uses (and ROS 2 imports): the launch's
#: typed config, its process handling, the shared command-line flags, the real-time figure.
VERSION_FREE = ("ros/config.py", "ros/processes.py", "ros/options.py", "ros/rtf_figure.py", "ros2/config.py")
ROS_LIBRARIES = {"rospy", "rclpy", "rosgraph", "rosbag", "roslib", "rclpy_message_converter"}


def ros_library_imports(text: str) -> set[str]:
    """The ROS client libraries a module's source imports, anywhere in it (a function's body too)."""
    found: set[str] = set()
    for node in ast.walk(ast.parse(text)):
        if isinstance(node, ast.Import):
            found.update(a.name.split(".")[0] for a in node.names)
        elif isinstance(node, ast.ImportFrom) and not node.level and node.module:
            found.add(node.module.split(".")[0])
    return found & ROS_LIBRARIES


@pytest.mark.parametrize("rel", VERSION_FREE)
def test_the_shared_ros_modules_import_no_ros_library(rel):
    """The config, the process handling, the flags and the figure that ROS 1 and ROS 2 share
    import neither rospy nor rclpy (so the command line and either version can use them)."""
    assert not ros_library_imports((SRC / rel).read_text()), rel


def test_the_ros_library_check_sees_one():
    text = "def f():\n    import rclpy.node\n    from rospy import Publisher\n"
    assert ros_library_imports(text) == {"rclpy", "rospy"}
