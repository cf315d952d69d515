"""The documentation pages that words for users point to, named by their titles.

The documentation (docs/), the examples and the setup scripts are in the source repository
and its source distribution, not in the wheel: a help text, an error or a report line
names a page by its title and says where it is, ``doc("terrain")`` ->
``the documentation page "Terrain", docs/terrain.md in the source repository``. A leaf
module: it imports nothing.
"""

from __future__ import annotations

#: Page name (docs/<name>.md) -> the opening words of its title.
TITLES: dict[str, str] = {
    "architecture": "Architecture",
    "cpg": "The neuronal-astrocytic CPG",
    "energy": "The chip's energy",
    "gaits": "Three gaits, steering and walking backward",
    "network-format": "The network file format",
    "reliability": "Reliability",
    "ros": "The ROS 1 interface",
    "ros2": "The ROS 2 interface",
    "senses": "Senses and reflexes",
    "terrain": "Terrain",
    "tune": "Tuning",
}

#: Said after a path that only the source repository has.
IN_SOURCE = "in the source repository"


def doc(name: str) -> str:
    """``the documentation page "<title>", docs/<name>.md in the source repository``."""
    return f'the documentation page "{TITLES[name]}", docs/{name}.md {IN_SOURCE}'
