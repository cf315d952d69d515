"""Where ROS 2 lives and the environment of a ROS 2 process.

The Jazzy wheels are installed (by ``scripts/setup_ros2.sh``) into a prefix beside the
virtual environment, ``<venv>/ros2-jazzy``, not into its site-packages: their message
packages have the import names of Debian's ROS 1 ones and would shadow them. A ROS 2
process gets the prefix's site-packages on ``PYTHONPATH``, its libraries on
``LD_LIBRARY_PATH`` (read by the dynamic loader at process start, hence a re-exec),
``AMENT_PREFIX_PATH`` and Fast DDS as the middleware. Isolation: discovery on loopback
(``ROS_AUTOMATIC_DISCOVERY_RANGE=LOCALHOST``) unless widened, a domain id, the logs
under the run's folder (``ROS_LOG_DIR``, ``ROS_HOME``).

``python -m astrocpg.ros2.env --check`` says whether a ROS 2 process imports rclpy and
tf2_msgs.
"""

from __future__ import annotations

import glob
import os
import subprocess
import sys
from pathlib import Path

from ..errors import AstrocpgError

#: Environment variable naming the prefix (default: <venv>/ros2-jazzy).
PREFIX_VAR = "ASTROCPG_ROS2_PREFIX"
#: Set in a process whose environment is already the ROS 2 one (no second re-exec).
READY_VAR = "ASTROCPG_ROS2_ENV"
RMW = "rmw_fastrtps_cpp"
#: ROS 2's discovery ranges (ROS_AUTOMATIC_DISCOVERY_RANGE); LOCALHOST is the default here.
DISCOVERY_RANGES = ("localhost", "subnet", "off")
MAX_DOMAIN_ID = 101  # Fast DDS on Linux: 0..101 (ports above 65535 beyond it)


def prefix() -> Path:
    return Path(os.environ.get(PREFIX_VAR) or Path(sys.prefix) / "ros2-jazzy")


def site_packages(pfx: Path | None = None) -> Path:
    pfx = prefix() if pfx is None else pfx
    return pfx / "lib" / f"python{sys.version_info.major}.{sys.version_info.minor}" / "site-packages"


def installed() -> bool:
    return (site_packages() / "rclpy").is_dir() and (site_packages() / "tf2_msgs").is_dir()


def require_installed() -> None:
    if not installed():
        raise RuntimeError(f"ROS 2 Jazzy (rclpy and tf2_msgs) is not installed at {prefix()}: in the source "
                           "repository, `make ros2` (`bash scripts/setup_ros2.sh .venv`) installs the ros2 extra's "
                           f"wheels there and builds tf2_msgs, which no wheel ships; {PREFIX_VAR} names another prefix")


def check_domain_id(value: object, param: str = "domain_id") -> int:
    try:
        d = int(value)  # type: ignore[call-overload]
        ok = str(d) == str(value).strip() or d == value
    except (TypeError, ValueError):
        ok = False
    if not ok or not 0 <= d <= MAX_DOMAIN_ID:
        raise AstrocpgError(param=param, value=value, reason=f"must be an integer from 0 to {MAX_DOMAIN_ID}")
    return d


def check_discovery(value: object, param: str = "discovery") -> str:
    v = str(value).lower()
    if v not in DISCOVERY_RANGES:
        raise AstrocpgError(param=param, value=value, reason=f"must be one of {', '.join(DISCOVERY_RANGES)}")
    return v


def ros2_env(base: dict | None = None, domain_id: int | None = None, discovery: str = "localhost",
             log_dir: str | os.PathLike | None = None, home: str | os.PathLike | None = None) -> dict:
    """The environment of a ROS 2 process (a copy of `base`, default os.environ)."""
    env = dict(os.environ if base is None else base)
    pfx = prefix()
    sp = site_packages(pfx)
    libs = [str(pfx / "lib"), *sorted(glob.glob(str(sp / "ros_*.libs")))]
    old_ld = env.get("LD_LIBRARY_PATH", "")
    env["LD_LIBRARY_PATH"] = os.pathsep.join(libs + ([old_ld] if old_ld else []))
    src = str(Path(__file__).resolve().parents[2])  # this astrocpg, first (a worktree's too)
    old_pp = [p for p in env.get("PYTHONPATH", "").split(os.pathsep) if p and p not in (src, str(sp))]
    env["PYTHONPATH"] = os.pathsep.join([src, str(sp), *old_pp])
    env["AMENT_PREFIX_PATH"] = str(pfx)
    env["RMW_IMPLEMENTATION"] = RMW
    # Synchronous writes: measured here, asynchronous ones (a sending thread at normal
    # priority) gave a paced CPG node 41 deadline misses in 30 s on a loaded machine, none this way.
    env["RMW_FASTRTPS_PUBLICATION_MODE"] = "SYNCHRONOUS"
    env["_ROS_WHEELS_BOOTSTRAP_COMPLETE"] = "1"  # the wheels' own re-exec is not needed
    env[READY_VAR] = "1"
    env["ROS_AUTOMATIC_DISCOVERY_RANGE"] = check_discovery(discovery).upper()
    env.pop("ROS_LOCALHOST_ONLY", None)  # deprecated in Jazzy; the range above says it
    env.pop("ROS_STATIC_PEERS", None)
    if domain_id is not None:
        env["ROS_DOMAIN_ID"] = str(check_domain_id(domain_id))
    else:
        env.setdefault("ROS_DOMAIN_ID", "0")
    if log_dir is not None:
        env["ROS_LOG_DIR"] = str(log_dir)
    if home is not None:
        env["ROS_HOME"] = str(home)
    return env


def reexec_if_needed(argv: list[str] | None = None) -> None:
    """Make this process a ROS 2 one: re-exec it with `ros2_env` unless it already is.
    The run's own variables (domain id, discovery, logs) stay as the caller set them."""
    if os.environ.get(READY_VAR) == "1":
        return
    require_installed()
    env = ros2_env(discovery=os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "localhost").lower()
                   if os.environ.get("ROS_AUTOMATIC_DISCOVERY_RANGE", "").lower() in DISCOVERY_RANGES
                   else "localhost")
    args = sys.orig_argv if argv is None else argv
    sys.stdout.flush()
    sys.stderr.flush()
    os.execve(sys.executable, [sys.executable, *args[1:]], env)


def check() -> int:
    """Exit status 0 if a ROS 2 process imports rclpy and tf2_msgs (printing where)."""
    try:
        require_installed()
    except RuntimeError as e:
        print(f"[ros2] {e}", file=sys.stderr)
        return 1
    code = ("import rclpy, tf2_msgs.msg, sensor_msgs.msg, nav_msgs.msg, rosgraph_msgs.msg;"
            "rclpy.init(); n = rclpy.create_node('astrocpg_check');"
            "p = n.create_publisher(tf2_msgs.msg.TFMessage, '/tf', 1); n.destroy_node(); rclpy.shutdown();"
            "print('[ros2] rclpy', rclpy.__file__.rsplit('/', 2)[0], 'and tf2_msgs import; a TFMessage publisher works')")
    r = subprocess.run([sys.executable, "-c", code], env=ros2_env(), capture_output=True, text=True, timeout=60)
    sys.stdout.write(r.stdout)
    if r.returncode:
        sys.stderr.write(r.stderr[-2000:])
    return r.returncode


if __name__ == "__main__":
    if "--check" in sys.argv[1:]:
        sys.exit(check())
    print(prefix())
