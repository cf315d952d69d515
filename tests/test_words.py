"""Words for users describe features, never the tracker: no issue numbers in the package
(help texts, log lines, report titles), the README, the docs, the benchmarks' output or
the examples. The feature's name says what an issue number only points at."""

from __future__ import annotations

import re
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
SCOPES = ("src", "docs", "README.md", "benchmarks", "examples")
ISSUE = re.compile(r"\bissues?\s*#?\d", re.I)
#: Being replaced on a branch (the studies become a package); its replacement is scanned.
PENDING = {"src/astrocpg/experiments/study.py"}


def files() -> list[Path]:
    out: list[Path] = []
    for s in SCOPES:
        p = ROOT / s
        out.extend([p] if p.is_file() else
                   [f for f in p.rglob("*") if f.is_file() and f.suffix in (".py", ".md", ".toml", ".txt", ".html")])
    return out


def test_no_issue_numbers_in_words_for_users():
    hits = []
    for f in files():
        rel = f.relative_to(ROOT).as_posix()
        if rel in PENDING:
            continue
        for i, line in enumerate(f.read_text(errors="replace").splitlines(), 1):
            if ISSUE.search(line):
                hits.append(f"{rel}:{i}: {line.strip()[:100]}")
    assert not hits, "\n".join(hits)


def test_no_issue_numbers_in_any_help_text():
    from astrocpg.cli import build_parser
    import argparse

    def walk(p: argparse.ArgumentParser) -> list[str]:
        texts = [p.format_help()]
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                for sp in a.choices.values():
                    texts += walk(sp)
        return texts

    bad = [t for t in walk(build_parser()) if ISSUE.search(t)]
    assert not bad, bad[0][:400]


# -- words for the wheel's users: no path the wheel does not ship, unless said where it is ---------
#: A path of the source repository only (the wheel ships the package, not these folders).
REPO_PATH = re.compile(r"\b(docs|scripts|examples)/[\w./-]+")
IN_SOURCE = "in the source repository"


def repo_paths_unplaced(text: str) -> list[str]:
    """The source-repository paths in ``text`` with no "in the source repository" near them
    (within 80 characters either side, whitespace folded: help texts are wrapped)."""
    flat = " ".join(text.split())
    return [m.group(0) for m in REPO_PATH.finditer(flat)
            if IN_SOURCE not in flat[max(0, m.start() - 80): m.end() + 80]]


def test_repo_paths_unplaced_finds_a_bare_path():
    assert repo_paths_unplaced("run `bash scripts/setup_ros.sh .venv` from the root") == ["scripts/setup_ros.sh"]
    assert repo_paths_unplaced('see "Terrain", docs/terrain.md in the source repository') == []


def test_the_pages_named_exist_with_those_titles():
    from astrocpg.docpages import TITLES, doc

    for name, title in TITLES.items():
        page = ROOT / "docs" / f"{name}.md"
        assert page.is_file(), page
        heading = page.read_text().splitlines()[0]
        assert heading.startswith(f"# {title}"), (name, heading)
        assert repo_paths_unplaced(doc(name)) == [] and title in doc(name)


def test_ros_help_and_setup_messages_tell_a_wheel_user_what_to_do(monkeypatch):
    """Every command's help, the setup hints, the network summary and the report's sources name a
    documentation page or a script only with where it is, and give a command a wheel's user can run."""
    import argparse

    from astrocpg.cli import build_parser
    from astrocpg.experiments.claims import CLAIMS
    from astrocpg.experiments.network_summary import summary_text
    from astrocpg.cpg.params import as_params
    from astrocpg.ros import master, viz
    from astrocpg.ros2 import env

    def helps(p: argparse.ArgumentParser) -> list[str]:
        out = [p.format_help()]
        for a in p._actions:
            if isinstance(a, argparse._SubParsersAction):
                for sp in a.choices.values():
                    out += helps(sp)
        return out

    texts = helps(build_parser())  # every command's help, the ROS commands' included
    monkeypatch.setattr(env, "installed", lambda: False)
    try:
        env.require_installed()
    except RuntimeError as e:
        texts.append(str(e))
    else:
        raise AssertionError("require_installed() did not refuse")
    texts += [master.SETUP_HINT, viz.SETUP, summary_text(as_params(None))]
    texts += [c.source for c in CLAIMS] + [c.rule for c in CLAIMS]
    bad = {p for t in texts for p in repo_paths_unplaced(t)}
    assert not bad, bad
    assert "apt-get install -y ros-core python3-rospy" in master.SETUP_HINT
    assert "--system-site-packages" in master.SETUP_HINT
    assert "apt-get install -y rviz xvfb" in viz.SETUP


def test_the_ros_packages_named_are_the_setup_scripts():
    """The packages the hints tell to install are the ones scripts/setup_ros.sh installs."""
    from astrocpg.ros.master import ROS1_PACKAGES, ROS1_TOOL_PACKAGES

    script = (ROOT / "scripts" / "setup_ros.sh").read_text()

    def array(name: str) -> tuple[str, ...]:
        m = re.search(rf"^{name}=\((.*?)\)", script, re.S | re.M)
        assert m, name
        return tuple(m.group(1).split())

    assert array("PKGS") == ROS1_PACKAGES
    assert array("TOOL_PKGS") == ROS1_TOOL_PACKAGES
