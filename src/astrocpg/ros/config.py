"""A ROS launch's options as one typed value, checked when it is built.

`LaunchConfig` holds what `astrocpg ros launch` (ROS 1) and `astrocpg ros2 launch` share;
`Ros1Launch` adds ROS 1's own options (the master, RViz, the bag's format) and
`astrocpg.ros2.config.Ros2Launch` those of ROS 2 (the domain, the live view, the gait).
Building one checks every field: a bad value is an `AstrocpgError` naming the field and
the value in one line, before any process exists (the command line turns it into exit
status 2). What only this machine can answer (a display for RViz, an installed extra, a
bag path that can be written) the launch asks in `preflight`, still before it starts
anything.

Nothing here imports rospy, rclpy, numpy or MuJoCo: the command line builds a config
after parsing, and ROS 2 builds on this one.

An option both launches take is one field of `LaunchConfig` (with its default), its
check in `LaunchConfig._check`, and the nodes' flags it becomes in `sim_args` /
`cpg_args`; an option of one launch goes the same way into its subclass.
"""

from __future__ import annotations

import math
import os
from dataclasses import dataclass, fields, replace
from pathlib import Path
from typing import TYPE_CHECKING, Any, Literal, Sequence, TypeVar, get_args

from ..checks import MAX_DURATION_S, case_hint
from ..defaults import ROS_NS
from ..errors import AstrocpgError
from .names import check_namespace

if TYPE_CHECKING:
    from ..cpg.schedule import RateSchedule

#: ``paced``: the wall clock at 100 Hz; ``lockstep``: simulated time, exact.
Mode = Literal["paced", "lockstep"]
#: ``schedule``: the launch drives the CPG with the input-rate schedule; ``none``: nothing
#: built in, the robot stands until an outside node publishes a rate, a velocity or a goal.
Drive = Literal["schedule", "none"]
#: A bag's format: ``ros1`` (FILE.bag, rosbag record) or ``ros2`` (a rosbag2 directory, MCAP).
BagFormat = Literal["ros1", "ros2"]

MODES: tuple[str, ...] = get_args(Mode)
DRIVES: tuple[str, ...] = get_args(Drive)
BAG_FORMATS: tuple[str, ...] = get_args(BagFormat)

C = TypeVar("C", bound="LaunchConfig")


def check_choice(value: object, choices: Sequence[str], param: str) -> str:
    """`value` if it is one of `choices` (written exactly so), else the one-line error."""
    if not isinstance(value, str) or value not in choices:
        raise AstrocpgError(param=param, value=value, reason=f"must be one of {', '.join(choices)}")
    return value


def check_factor(value: object, param: str) -> float:
    """A positive, finite factor (``max_speed``)."""
    try:
        x = float(value)  # type: ignore[arg-type]
    except (TypeError, ValueError):
        x = float("nan")
    if isinstance(value, bool) or not math.isfinite(x) or x <= 0:
        raise AstrocpgError(param=param, value=value, reason="must be a positive, finite factor")
    return x


#: A bag's format by its name's extension (`bag_format`).
BAG_EXTENSIONS: dict[str, BagFormat] = {".bag": "ros1", ".mcap": "ros2"}


def bag_format(name: object, param: str, fmt: str | None = None, writes: Sequence[str] = BAG_FORMATS,
               who: str | None = None) -> BagFormat:
    """The one naming rule of every bag option (walk's ``--bag``, ``ros launch --record``,
    ``ros2 launch --record``): the bag's format, else AstrocpgError naming ``param`` and ``name``.

    ``NAME.mcap`` is a ROS 2 bag, the rosbag2 directory ``NAME/`` (MCAP storage); ``NAME.bag`` a
    ROS 1 bag file. A name without an extension is a ROS 2 bag directory of that very name
    where the format is known: ``fmt="ros2"`` (``ros launch --format``) or a command that writes
    ROS 2 bags only (``writes``); a ROS 1 bag always needs ``.bag`` (``rosbag record`` adds it
    to any other name). Any other extension (``run.txt``) is refused, as is a name whose
    extension ``fmt`` contradicts or a format the command does not write."""
    if not isinstance(name, (str, os.PathLike)) or str(name).strip() == "":
        raise AstrocpgError(param=param, value=name, who=who, reason="must be a bag's name such as run.mcap")
    suffix = Path(name).suffix
    by_name = BAG_EXTENSIONS.get(suffix)
    if suffix and by_name is None:
        names = " or ".join(f"NAME{e} (a {'ROS 1' if f == 'ros1' else 'ROS 2'} bag)"
                            for e, f in BAG_EXTENSIONS.items() if f in writes)
        raise AstrocpgError(param=param, value=str(name), who=who,
                            reason=f"has the extension {suffix!r}, which no bag has: name it {names}"
                                   + case_hint(suffix, BAG_EXTENSIONS))
    got = by_name or fmt or (writes[0] if len(writes) == 1 else None)
    if got is None:
        raise AstrocpgError(param=param, value=str(name), who=who,
                            reason="needs the extension .bag (ROS 1) or .mcap (ROS 2), or say --format ros1|ros2")
    if fmt is not None and got != fmt:
        raise AstrocpgError(param=param, value=str(name), who=who,
                            reason=f"is a {'ROS 1' if got == 'ros1' else 'ROS 2'} bag's name, and --format says "
                                   f"{fmt}: name it NAME{'.mcap' if fmt == 'ros2' else '.bag'}")
    if got not in writes:
        raise AstrocpgError(param=param, value=str(name), who=who,
                            reason="names a ROS 1 bag, and this command writes ROS 2 bags (MCAP): name it NAME.mcap "
                                   "(a ROS 1 bag: astrocpg ros launch --record FILE.bag)")
    if got == "ros1" and suffix != ".bag":
        raise AstrocpgError(param=param, value=str(name), who=who,
                            reason="needs the extension .bag: a ROS 1 bag's name ends in .bag (rosbag record adds it "
                                   "to any other name)")
    return got  # type: ignore[return-value]


def check_bag_file(path: str, param: str) -> Path:
    """A ROS 1 bag file that can be created at `path` (not a folder, in a writable folder): resolved."""
    from ..checks import nearest_existing, writable_folder

    nearest_existing(path, param, "bag name")  # a name the system takes, or one line
    p = Path(path).resolve()
    if p.is_dir():
        raise AstrocpgError(param=param, value=path, reason="is a folder; a ROS 1 bag is a file")
    probe = p.parent
    while not probe.exists():
        probe = probe.parent
    if not writable_folder(probe):
        raise AstrocpgError(param=param, value=path, reason=f"cannot be written ({probe} is not a writable folder)")
    return p


@dataclass(frozen=True)
class LaunchConfig:
    """What both launches take (the command line's flags, named as the library names them)."""

    mode: Mode = "paced"
    duration_s: float = 60.0
    seed: int = 1
    schedule: str = "walk"
    drive: Drive = "schedule"
    ns: str = ROS_NS
    record: str | None = None
    out_dir: str | None = None
    max_speed: float | None = None
    realtime: bool = False
    terrain: str | None = None
    terrain_seed: int = 1
    quiet: bool = False
    #: The CPG node's senses (docs/senses.md), read from the robot's topics; the simulated
    #: world's obstacles ("X,Y,R"), which the simulator publishes on <ns>/obstacles.
    senses: str = "off"
    obstacles: tuple[str, ...] = ()

    def __post_init__(self) -> None:
        self._check()

    def _set(self, name: str, value: Any) -> None:
        """Store a checked (normalised) value in this frozen instance."""
        object.__setattr__(self, name, value)

    def _check(self) -> None:
        """Every field's own check, in the order the command line lists them; subclasses add theirs."""
        from ..checks import MIN_DURATION_S, check_duration, check_seed

        self._set("mode", check_choice(self.mode, MODES, "mode"))
        self._set("duration_s", check_duration(self.duration_s, min_s=MIN_DURATION_S))
        self._set("seed", check_seed(self.seed))
        self.rate_schedule()  # the schedule's own parser names it
        self._set("drive", check_choice(self.drive, DRIVES, "drive"))
        check_namespace(self.ns)
        for name in ("record", "out_dir", "terrain"):
            v = getattr(self, name)
            if v is not None and not isinstance(v, (str, os.PathLike)):
                raise AstrocpgError(param=name, value=v, reason="must be text (a file name or a spec)")
            if v is not None:
                self._set(name, os.fspath(v))
        if self.max_speed is not None:
            self._set("max_speed", check_factor(self.max_speed, "max_speed"))
            if self.mode != "lockstep":
                raise AstrocpgError(param="max_speed", value=self.max_speed, reason="applies to --mode lockstep only")
        if self.terrain is not None:
            from ..robot.terrain import Terrain

            Terrain.parse(self.terrain)
        self._set("terrain_seed", check_seed(self.terrain_seed, param="terrain_seed"))
        self._check_senses()
        for f in fields(self):  # the yes/no options, a subclass's too: True or False, not "no"
            if f.type == "bool" and not isinstance(getattr(self, f.name), bool):
                raise AstrocpgError(param=f.name, value=getattr(self, f.name), reason="must be True or False")

    def _check_senses(self) -> None:
        """``senses`` as the nodes' ``--senses`` takes it (written canonically), ``obstacles``
        as ``--obstacle`` (a list from the command line, None for none); the defaults load
        nothing."""
        if self.senses != "off":
            from ..cpg.senses import SensesConfig

            self._set("senses", str(SensesConfig.parse(self.senses)))
        obs = () if self.obstacles is None else self.obstacles
        if isinstance(obs, str) or not all(isinstance(o, str) for o in obs):
            raise AstrocpgError(param="obstacles", value=self.obstacles, reason="must be a list of 'X,Y,R' texts")
        if obs:
            from ..robot.obstacles import parse_obstacles

            try:
                parsed = parse_obstacles(list(obs), self.terrain)
            except AstrocpgError as e:  # named as the field (and its flag, --obstacle)
                raise AstrocpgError(param="obstacles", value=e.value, reason=e.reason) from None
            obs = tuple(f"{o.x!r},{o.y!r},{o.r!r}" for o in parsed)
        self._set("obstacles", tuple(obs))

    def rate_schedule(self) -> RateSchedule:
        """The input-rate schedule over the run's duration."""
        from ..cpg.schedule import RateSchedule

        return RateSchedule.from_spec(self.schedule, self.duration_s)

    def but(self: C, **changes: Any) -> C:
        """A copy with these fields changed, checked again (``config.but(mode="lockstep")``)."""
        return replace(self, **changes)

    def sim_args(self, out: Path) -> list[str]:
        """The simulator node's flags that follow from the shared options. Paced: it runs
        until stopped (it starts before the CPG node has compiled its network);
        lockstep: exactly the run's ticks."""
        args = ["--ns", self.ns, "--mode", self.mode, "--log", str(out / "sim.npz"),
                "--duration", str(self.duration_s if self.mode == "lockstep" else 0)]
        if self.max_speed is not None:
            args += ["--max-speed", str(self.max_speed)]
        if self.terrain is not None:
            args += ["--terrain", self.terrain, "--terrain-seed", str(self.terrain_seed)]
        return args + [a for ob in self.obstacles for a in ("--obstacle", ob)]

    def cpg_args(self, out: Path) -> list[str]:
        """The CPG node's flags that follow from the shared options (the input it starts
        from is each launch's: its schedule, or `standing_args`)."""
        args = ["--ns", self.ns, "--mode", self.mode, "--duration", str(self.duration_s), "--seed", str(self.seed),
                "--stats", str(out / "cpg_stats.json"), "--log", str(out / "cpg.npz")]
        if self.realtime:
            args += ["--realtime"]
        if self.senses != "off":
            args += ["--senses", self.senses]
        return args

    def standing_args(self) -> list[str]:
        """``drive="none"``: the CPG node starts at the sensory-noise rate (standing)."""
        from ..cpg.commands import NOISE_HZ

        return ["--initial-rate", str(NOISE_HZ)]


@dataclass(frozen=True)
class Ros1Launch(LaunchConfig):
    """`astrocpg ros launch`: the shared options and ROS 1's own.

    ``record``: FILE.bag (ROS 1, recorded live by ``rosbag record``) or FILE.mcap / any
    name with ``record_format="ros2"`` (a rosbag2 directory written from the nodes' logs
    after the run). ``master``: a running ROS master to use (default: a roscore of the
    launch's own). ``ros_ip``: the address the master and nodes bind to (default
    loopback). ``tf``: robot_state_publisher with the URDF as ``/robot_description``.
    ``rviz``: RViz with the shipped configuration (needs DISPLAY); ``rviz_linger_s``:
    seconds RViz stays open after the run (None: until it is closed; only with ``rviz``)."""

    record_format: BagFormat | None = None
    master: str | None = None
    ros_ip: str | None = None
    tf: bool = True
    rviz: bool = False
    rviz_linger_s: float | None = None

    def _check(self) -> None:
        super()._check()
        if self.record_format is not None:
            check_choice(self.record_format, BAG_FORMATS, "record_format")
        if self.record is not None:
            self.bag_format()
        if self.master is not None:
            from .master import check_master_uri

            self._set("master", check_master_uri(self.master))
        if self.ros_ip is not None:
            from .master import check_ros_ip

            self._set("ros_ip", check_ros_ip(self.ros_ip))
        if self.rviz_linger_s is not None and (isinstance(self.rviz_linger_s, bool) or not isinstance(
                self.rviz_linger_s, (int, float)) or not math.isfinite(self.rviz_linger_s)
                or not 0 <= self.rviz_linger_s <= MAX_DURATION_S):
            raise AstrocpgError(param="rviz_linger_s", value=self.rviz_linger_s,
                                reason=f"must be a number of seconds in 0..{MAX_DURATION_S:g} s "
                                       "(unset: until RViz is closed)")
        if self.rviz_linger_s is not None and self.rviz is not True:
            raise AstrocpgError(param="rviz_linger_s", value=self.rviz_linger_s, reason="applies to --rviz only")

    @property
    def bind_ip(self) -> str:
        """The address the master and the nodes bind to."""
        return self.ros_ip or "127.0.0.1"

    def bag_format(self) -> BagFormat | None:
        """The bag's format: by the name's extension (``.bag``: ROS 1, ``.mcap``: ROS 2), else
        ``record_format`` (which must agree with an extension); None without ``record``
        (`bag_format`, the naming rule of every bag option)."""
        if self.record is None:
            return None
        return bag_format(self.record, "record", self.record_format)

    def preflight(self) -> Path | None:
        """What only this machine can say, before anything starts: the bag can be written
        (the ROS 2 bag libraries installed for FILE.mcap), RViz can open. The bag's
        resolved path (None: no bag)."""
        rec = None
        if self.record is not None:
            if self.bag_format() == "ros2":
                from ..extras import require_extra
                from .bag2 import check_bag2_path

                require_extra("rosbags", "ros", "recording a ROS 2 bag", param="record")
                rec = check_bag2_path(self.record, param="record").resolve()
            else:
                rec = check_bag_file(self.record, "record")
        if self.rviz:
            if not os.environ.get("DISPLAY"):
                raise AstrocpgError(param="rviz", value=True, reason="needs an X display and DISPLAY is not set "
                                    "(without a screen: Xvfb :99 & DISPLAY=:99 astrocpg ros launch --rviz ...)")
            from .viz import rviz_cmd

            try:
                rviz_cmd()
            except RuntimeError as e:
                raise AstrocpgError(param="rviz", value=True, reason=str(e)) from None
        return rec
