"""`astrocpg ros2 launch`'s options: the options every launch shares
(`astrocpg.ros.config.LaunchConfig`) and ROS 2's own, as one typed value checked when it
is built. Imports no rclpy (nor numpy or MuJoCo): the command line builds it."""

from __future__ import annotations

import argparse
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from ..errors import AstrocpgError
from ..ros.config import Drive, LaunchConfig, Mode  # noqa: F401  (the inherited fields' types, for the API reference)
from ..ros.config import bag_format

#: ROS_AUTOMATIC_DISCOVERY_RANGE: ``localhost`` (loopback only), ``subnet`` or ``off``
#: (`astrocpg.ros2.env.DISCOVERY_RANGES`).
Discovery = Literal["localhost", "subnet", "off"]

#: The live view's address when ``--live`` is given without ``--live-host`` or ``--live-port``.
LIVE_HOST, LIVE_PORT = "127.0.0.1", 8765


def check_live_flags(args: Any) -> None:
    """``--live-host`` and ``--live-port`` (walk, ros2 launch) set the live view's address, so they
    need ``--live``: without it they would be ignored, and are refused naming the flag (their
    parsers' default is None: not given; `Ros2Launch` and the walk take None as the default)."""
    if not getattr(args, "live", False):
        for dest in ("live_port", "live_host"):
            if getattr(args, dest, None) is not None:
                raise AstrocpgError(param=dest, value=getattr(args, dest),
                                    reason="sets the live view's address, which only --live serves: add --live")


def require_foxglove() -> None:
    """The live extra (foxglove-sdk, rosbags), or the one-line error naming --live and its pip command."""
    from ..extras import require_extra

    require_extra("foxglove", "live", "the live view", param="live")
    require_extra("rosbags", "live", "the live view", param="live")


def check_live_address(host: str, port: int) -> str:
    """The live view's address: an IP address and a port 0..65535 (0: any free port), else
    AstrocpgError naming ``live_host`` or ``live_port``; the address as written canonically."""
    from ..ros.master import check_ros_ip

    host = check_ros_ip(host, param="live_host")
    if isinstance(port, bool) or not isinstance(port, int) or not 0 <= port <= 65535:
        raise AstrocpgError(param="live_port", value=port, reason="must be a port number 0..65535")
    return host


def live_options(live: bool = False, live_host: str | None = None, live_port: int | None = None) -> tuple[str, int]:
    """walk's ``--live``, ``--live-host`` and ``--live-port``: the address flags need ``--live``
    (`check_live_flags`) and make a valid address (`check_live_address`); the address, the
    defaults filled in. Light (no numpy, no socket opened): checked before the walk's modules load."""
    check_live_flags(argparse.Namespace(live=live, live_host=live_host, live_port=live_port))
    host = LIVE_HOST if live_host is None else live_host
    port = LIVE_PORT if live_port is None else live_port
    return check_live_address(host, port), port


@dataclass(frozen=True)
class Ros2Launch(LaunchConfig):
    """The shared options and ROS 2's: ``record`` a rosbag2 directory FILE.mcap/ (MCAP
    storage), recorded live; ``gait`` and ``params`` the CPG node's; ``domain_id`` the
    run's ROS_DOMAIN_ID (None: the environment's, else 0); ``discovery`` how far it looks
    for peers; ``live``: serve the run over the Foxglove WebSocket protocol on
    ``live_host``:``live_port`` (0: any free port)."""

    gait: str = "tripod"
    params: str | None = None
    domain_id: int | None = None
    discovery: Discovery = "localhost"
    live: bool = False
    live_host: str = LIVE_HOST
    live_port: int = LIVE_PORT

    def _check(self) -> None:
        from ..cpg.commands import check_gait
        from .env import check_discovery, check_domain_id

        super()._check()
        if self.record is not None:  # ROS 2 bags only (the naming rule of every bag option)
            bag_format(self.record, "record", writes=("ros2",))
        self._set("gait", check_gait(self.gait))
        if self.domain_id is not None:
            self._set("domain_id", check_domain_id(self.domain_id))
        self._set("discovery", check_discovery(self.discovery))
        # None: the default (the command line's when --live-host or --live-port is not given)
        port = LIVE_PORT if self.live_port is None else self.live_port
        self._set("live_host", check_live_address(LIVE_HOST if self.live_host is None else self.live_host, port))
        self._set("live_port", port)

    def preflight(self) -> Path | None:
        """What only this machine can say, before anything starts: the parameter set
        loads, the bag's directory can be created (and is not the run's folder), the live
        view's libraries are installed. The bag's resolved path (None: no bag)."""
        if self.params:
            from ..cpg.params import load_params

            load_params(self.params)
        rec = None
        if self.record is not None:
            from ..ros.bag2 import check_bag2_path

            rec = check_bag2_path(self.record, param="record").resolve()
            if self.out_dir is not None and Path(self.out_dir).resolve() == rec:
                raise AstrocpgError(param="record", value=self.record, reason=f"would be the run's folder "
                                    f"{self.out_dir} (give another name)")
        if self.live:
            require_foxglove()
        return rec
