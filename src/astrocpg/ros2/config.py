"""`astrocpg ros2 launch`'s options: the options every launch shares
(`astrocpg.ros.config.LaunchConfig`) and ROS 2's own, as one typed value checked when it
is built. Imports no rclpy (nor numpy or MuJoCo): the command line builds it."""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

from ..errors import AstrocpgError
from ..ros.config import Drive, LaunchConfig, Mode  # noqa: F401  (the inherited fields' types, for the API reference)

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
        from ..ros.master import check_ros_ip
        from .env import check_discovery, check_domain_id

        super()._check()
        if self.record is not None and Path(self.record).suffix != ".mcap":
            raise AstrocpgError(param="record", value=self.record, reason="needs the extension .mcap (a ROS 2 bag)")
        self._set("gait", check_gait(self.gait))
        if self.domain_id is not None:
            self._set("domain_id", check_domain_id(self.domain_id))
        self._set("discovery", check_discovery(self.discovery))
        # None: the default (the command line's when --live-host or --live-port is not given)
        self._set("live_host", check_ros_ip(LIVE_HOST if self.live_host is None else self.live_host,
                                            param="live_host"))
        if self.live_port is None:
            self._set("live_port", LIVE_PORT)
        if isinstance(self.live_port, bool) or not isinstance(self.live_port, int) or not 0 <= self.live_port <= 65535:
            raise AstrocpgError(param="live_port", value=self.live_port, reason="must be a port number 0..65535")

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
            from .live import require_foxglove

            require_foxglove()
        return rec
