"""The senses' videos of docs/senses.md: the robot climbing steps:40 and passing an obstacle.

    MUJOCO_GL=egl python scripts/senses_videos.py --out docs/media [--only steps|obstacle]

Each clip is a run of the library's own experiments (`astrocpg.walk`, `astrocpg.approach`,
senses on), replayed offscreen from its logged poses at 480 x 360 and 15 frames a second
(the obstacle's at three times the speed), so that each file is a few MB. It prints each run's
figures beside the file it wrote.
"""

from __future__ import annotations

import argparse
import sys
import time
from pathlib import Path

#: name -> what it shows, for the print-out
CLIPS = {
    "steps": "walk --schedule 0:35 --duration 20 --terrain steps:40 --senses on --seed 3",
    "obstacle": "approach --target 3,0 --obstacle 1.5,0,0.15 --duration 62 --senses on --seed 1",
}
SIZE = (480, 360)
FPS = 15


def steps(out: Path) -> str:
    from astrocpg import walk
    from astrocpg.robot.render import replay_video

    r = walk("0:35", duration_s=20.0, seed=3, terrain="steps:40", senses="on", progress=False)
    path = out / "senses-steps40.mp4"
    replay_video(r.log.qpos, r.log.time_s, path, terrain=r.log.terrain, terrain_seed=r.log.terrain_seed,
                 fps=FPS, width=SIZE[0], height=SIZE[1])
    return f"x {r.log.position[-1, 0]:.2f} m after 20 s, fell: {r.summary['fell']}"


def obstacle(out: Path) -> str:
    from astrocpg import approach
    from astrocpg.robot.render import replay_video

    r = approach(["3,0"], obstacles=["1.5,0,0.15"], duration_s=62.0, seed=1, senses="on")
    path = out / "senses-obstacle.mp4"
    replay_video(r.qpos, r.time_s, path, terrain=r.terrain, terrain_seed=r.terrain_seed, fps=FPS,
                 obstacles=r.obstacles, width=SIZE[0], height=SIZE[1], speed=3.0)
    t = r.summary["targets"][0]
    return (f"target reached: {t['reached']} at {t['time_to_reach_s']} s; closest clearance to the obstacle "
            f"{r.summary['closest_obstacle_clearance_m']:.2f} m (played at three times the speed)")


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True, help="folder for the MP4 files")
    ap.add_argument("--only", choices=sorted(CLIPS), help="one clip only")
    a = ap.parse_args(argv)
    from astrocpg.experiments.outdir import OutputError, prepare_outdir

    try:  # before the walks: a folder that cannot be made or written is one line, exit status 2
        out = prepare_outdir(a.out)
    except OutputError as e:
        ap.error(e.render("--out", who=False))
    for name in [a.only] if a.only else list(CLIPS):
        t0 = time.perf_counter()
        what = {"steps": steps, "obstacle": obstacle}[name](out)
        print(f"{name} (astrocpg {CLIPS[name]}): {what}; {time.perf_counter() - t0:.0f} s", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
