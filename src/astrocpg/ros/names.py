"""The topic namespace (``--ns``) and node names (``--wait-for``) of both ROS versions: one
rule each, checked before any node starts.

Every topic of a run is ``<ns>/<name>`` (`astrocpg.ros.protocol.Topics`). A namespace
that is not a ROS graph name would fail only inside the nodes, differently in each
version (ROS 1: a flood of "unable to register publication" and a robot that never
moves; ROS 2: an exception of rclpy). The rule is what both accept: parts separated by
single slashes, each of letters, digits and underscores, not starting with a digit
(``/hexapod``, ``robot_2/legs``); a leading or trailing slash is optional, and an empty
namespace (or ``/``) puts the topics at the root. A light module (no rospy, rclpy,
numpy): the command line checks ``--ns`` with it while parsing.
"""

from __future__ import annotations

import re

from ..errors import AstrocpgError

#: One part of a namespace (ROS 2 refuses a part that starts with a digit; ROS 1 a space, a dash...).
PART = re.compile(r"[A-Za-z_][A-Za-z0-9_]*")
#: The longest namespace taken: the topics under it must stay within ROS 2's name length (255).
MAX_NS_CHARS = 180
RULE = ("is not a ROS namespace: parts separated by single slashes, each of letters, digits and underscores, "
        "not starting with a digit (e.g. /hexapod)")


def check_namespace(ns: object, param: str = "ns") -> str:
    """``ns`` if it is a topic namespace both ROS versions accept; else `AstrocpgError` naming ``param``."""
    if not isinstance(ns, str):
        raise AstrocpgError(param=param, value=ns, reason="must be a topic namespace such as /hexapod")
    inner = ns.strip("/")
    if inner and not all(PART.fullmatch(part) for part in inner.split("/")):
        raise AstrocpgError(param=param, value=ns, reason=RULE)
    if len(inner) > MAX_NS_CHARS:
        raise AstrocpgError(param=param, value=ns, reason=f"is longer than {MAX_NS_CHARS} characters")
    return ns


NODE_RULE = ("is not a ROS node name: letters, digits and underscores, not starting with a digit "
             "(e.g. astrocpg_recorder)")


def check_node_name(name: object, param: str = "wait_for") -> str:
    """``name`` if it can be a node's name in the graph (what a node waits for: ROS 2 takes
    no other), else `AstrocpgError` naming ``param``: a name no node can have would only be
    waited for in vain."""
    if not isinstance(name, str) or not PART.fullmatch(name) or len(name) > MAX_NS_CHARS:
        raise AstrocpgError(param=param, value=name, reason=NODE_RULE)
    return name
