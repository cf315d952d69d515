"""The experiments' command-line parsers: one ``register`` function per command.

`astrocpg.cli.COMMANDS` lists these (and the ROS commands) in the order ``--help`` shows
them. Each function adds one subcommand and names the function that runs it as
``"module:function"``: this module imports nothing heavy, so ``astrocpg --help``, a
command's ``--help`` and an argument error never load numpy, numba, MuJoCo or matplotlib;
the experiment's module is imported when its command runs. Flags mirror the library's
keywords (``--duration`` is ``duration_s``); the library checks every value.
"""

from __future__ import annotations

import argparse

from ..checks import (MAX_BATCH, MAX_PLACE_M, MAX_POPULATION, MAX_TRIALS, MAX_TUNE_SEEDS, MAX_WORKERS,
                      MIN_DURATION_S, MIN_POPULATION)
from ..commandline import count, duration, lazy, rate, seconds, seed, validated
from ..defaults import (
    APPROACH_DURATION_S, APPROACH_RADIUS_M, BURST_MAX_DURATION_S, FIG3_DURATION_S, FIG5_DURATION_S, FIG5_SCHEDULE,
    GAIT_CHOICES, GAIT_DURATION_S, GAIT_MAX_DURATION_S, SWEEP_RATES, FAULT_TABLE_DURATION_S, FAULT_TABLE_RATE_HZ,
    FAULT_TABLE_SEEDS, FAULT_TABLE_WORKERS, TERRAIN_FORMS,
)
from ..docpages import doc

Subparsers = argparse._SubParsersAction

PARAMS_HELP = "a parameter set: a TOML file or a shipped version (default: the package's)"
TERRAIN_HELP = f"the ground: {TERRAIN_FORMS} ({doc('terrain')})"
SENSES_HELP = ("the body's senses and reflexes on the chip: off (default: the paper's network), on (elevator, "
               "posture, heading), all, or a list such as elevator,heading (" + doc("senses") + ")")
#: `approach` leaves the heading hold out (it steers by the target's bearing: cpg.senses.steered).
APPROACH_SENSES_HELP = ("the body's senses and reflexes on the chip: off (default: the paper's network), on "
                        "(elevator, posture), all (elevator, load, posture), or a list such as elevator,load; "
                        "never heading: approach steers by the target's bearing (" + doc("senses") + ")")
#: Specs checked while parsing by the library's own parsers (which import numpy, not the simulators).
TERRAIN = validated("astrocpg.robot.terrain:Terrain.parse")
SCHEDULE = validated("astrocpg.cpg.schedule:RateSchedule.parse")
COMMANDS = validated("astrocpg.cpg.commands:CommandSchedule.parse")
FAULT = validated("astrocpg.faults:parse_fault", append=True)
PARAMS = validated("astrocpg.cpg.params:load_params")
NETWORK = validated("astrocpg.experiments.commands:network_file")
#: A study's inputs, checked while parsing by the studies' own (pure Python) parsers.
RATES = validated("astrocpg.experiments.grid:parse_rates")
GAITS = validated("astrocpg.experiments.grid:parse_gaits")
GAIT = validated("astrocpg.cpg.commands:check_gait")
TERRAINS = validated("astrocpg.experiments.grid:parse_terrains")
SENSES_AXIS = validated("astrocpg.experiments.grid:parse_senses")
SENSES_ONE = validated("astrocpg.cpg.senses:SensesConfig.parse")
STEERED_SENSES = validated("astrocpg.cpg.senses:parse_steered")
SWEPT_PARAM = validated("astrocpg.experiments.grid:parse_swept_param", append=True)
#: An obstacle "X,Y,R" (`astrocpg.robot.obstacles`, pure Python); walk's ROS 2 bag's name.
OBSTACLE = validated("astrocpg.robot.obstacles:Obstacle.parse", append=True)
#: An approach target "X,Y" (`astrocpg.checks`, pure Python).
TARGET = validated("astrocpg.checks:parse_target", append=True)
BAG = validated("astrocpg.experiments.commands:walk_bag")
#: At most one place for the trials (checked before the command's module is imported).
PLACEMENT = ("astrocpg.experiments.grid:check_placement", ("processes", "workers", "scheduler"))
SWEPT_VALUES = ("astrocpg.experiments.grid:check_sweep_params", ("param", "params"))
#: At most `MAX_TRIALS` walks in a sweep: its grid's cells times its trials.
SWEEP_SIZE = ("astrocpg.experiments.grid:check_sweep_size", ("rates", "trials", "param", "terrain", "gait", "senses"))
#: ``--video``: an offscreen renderer can be made here (MUJOCO_GL), before the run and its files.
VIDEO = ("astrocpg.robot.offscreen:check_video", ("video",))
#: ``MUJOCO_GL`` names a backend MuJoCo takes, for the commands whose main process may not
#: import MuJoCo before its output folder is made (their walks run in trial processes).
GL = ("astrocpg.robot.offscreen:check_gl_backend", ())
#: Rules that join flags, checked before the walk's modules load (numpy, numba, MuJoCo): the
#: obstacles on the terrain (and at most so many), the faults inside the run, the live view's address.
OBSTACLES = ("astrocpg.robot.obstacles:check_obstacles", ("obstacle", "terrain"))
FAULT_TIMES = ("astrocpg.faults:check_walk_faults", ("fault", "duration"))
LIVE = ("astrocpg.ros2.config:live_options", ("live", "live_host", "live_port"))


def emulate(sub: Subparsers) -> None:
    p = sub.add_parser("emulate", help="run a TOML network and write its probes (CSV and PNG)")
    p.add_argument("network", action=NETWORK,
                   help=f"network file (TOML; {doc('network-format')}), or a shipped network's name: gated_integrator")
    p.add_argument("--steps", type=int, required=True, help="number of 1 ms steps")
    p.add_argument("--probe", action="append", help="NAME.u, NAME.v, NAME.spikes or NAME.flag; repeatable")
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--no-plot", action="store_true", help="write the CSV only")
    p.set_defaults(func=lazy("astrocpg.experiments.emulate:_cmd"))


def network(sub: Subparsers) -> None:
    p = sub.add_parser("network", help="print the CPG's compartment and connection counts and every connection")
    p.add_argument("--summary", action="store_true", help="print the summary (the default and only view)")
    p.add_argument("--params", metavar="FILE", action=PARAMS, help=PARAMS_HELP)
    p.add_argument("--gaits", action="store_true",
                   help=f"the multi-gait network instead ({doc('gaits')}): compartments, synapses, Loihi 1 cores, rings")
    p.add_argument("--senses", default="off", action=SENSES_ONE,
                   help="also the network with these senses (on, all or a list of reflexes): its size and each "
                        "reflex's compartments (" + doc("senses") + ")")
    p.set_defaults(func=lazy("astrocpg.experiments.network_summary:run_network"))


def burst(sub: Subparsers) -> None:
    p = sub.add_parser("burst", help="the paper's Fig. 3 protocol on one bursting neuron (plot and summary.json)")
    p.add_argument("--seed", type=seed, default=0, help="Poisson input seed")
    p.add_argument("--duration", type=duration(BURST_MAX_DURATION_S), default=FIG3_DURATION_S,
                   help="seconds (the figure's protocol; longer holds the final 5 Hz), "
                        f"{MIN_DURATION_S:g}..{BURST_MAX_DURATION_S:g}")
    p.add_argument("--params", metavar="FILE", action=PARAMS, help=PARAMS_HELP)
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=lazy("astrocpg.experiments.burst:_cmd"))


def gait(sub: Subparsers) -> None:
    p = sub.add_parser("gait", help="the whole CPG under a constant input rate (raster and summary.json)")
    p.add_argument("--rate", type=rate, required=True, help="sensory Poisson rate, Hz (0..1000)")
    p.add_argument("--duration", type=duration(GAIT_MAX_DURATION_S), default=GAIT_DURATION_S,
                   help=f"seconds, {MIN_DURATION_S:g}..{GAIT_MAX_DURATION_S:g} "
                        "(default: %(default)s, two gait cycles at 20 Hz plus start-up)")
    p.add_argument("--seed", type=seed, default=0, help="Poisson input seed")
    p.add_argument("--params", metavar="FILE", action=PARAMS, help=PARAMS_HELP)
    p.add_argument("--out", required=True, help="output folder")
    p.set_defaults(func=lazy("astrocpg.experiments.gait:_cmd"))


def walk(sub: Subparsers) -> None:
    p = sub.add_parser("walk", help="walk the hexapod under an input-rate schedule (Fig. 5)")
    p.add_argument("--schedule", default=None, action=SCHEDULE,
                   help=f"'t:rate,...' seconds:Hz (default: the Fig. 5 protocol, {FIG5_SCHEDULE})")
    p.add_argument("--commands", default=None, metavar="T:key=value,...;...", action=COMMANDS,
                   help="gait commands instead of --schedule, e.g. '0:rate=35,gait=tripod;20:gait=wave;40:turn=0.6;"
                        f"80:direction=backward' (keys rate, gait {'|'.join(GAIT_CHOICES)}, turn -1..1 "
                        "(+ = counter-clockwise), direction forward|backward; " + doc("gaits") + ")")
    p.add_argument("--duration", type=seconds, default=FIG5_DURATION_S, help="seconds of simulated time")
    p.add_argument("--seed", type=seed, default=1, help="seed of the sensory Poisson input")
    p.add_argument("--params", metavar="FILE", action=PARAMS, help=PARAMS_HELP)
    p.add_argument("--terrain", default="flat", action=TERRAIN, help=TERRAIN_HELP)
    p.add_argument("--out", default="results/walk", help="output folder")
    p.add_argument("--video", action="store_true", help="also render video.mp4 offscreen")
    p.add_argument("--bag", metavar="FILE.mcap", action=BAG,
                   help="also write a ROS 2 bag: the rosbag2 directory FILE/ (MCAP storage), under --out unless "
                        "absolute; a name without an extension is that directory; any other extension is refused "
                        f"(bag names: {doc('ros')})")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--fault", action=FAULT, metavar="T:KIND:TARGET[:VALUE]",
                   help=f"inject a fault (repeatable): silence, stuck, limp, dropout, noise; {doc('reliability')}")
    p.add_argument("--live", action="store_true",
                   help=f"serve the run over the Foxglove WebSocket protocol, paced to real time ({doc('ros2')})")
    p.add_argument("--live-host", default=None, metavar="IP",
                   help="the live view's address, with --live (default: 127.0.0.1, loopback)")
    p.add_argument("--live-port", type=int, default=None, help="the live view's port, with --live (default: 8765)")
    p.add_argument("--senses", default="off", action=SENSES_ONE, help=SENSES_HELP)
    p.add_argument("--obstacle", action=OBSTACLE, metavar="X,Y,R",
                   help="a cylinder standing in the world at (X, Y) with radius R, in m (repeatable); within "
                        f"{MAX_PLACE_M:g} m of the start and on the terrain, as approach's targets")
    p.set_defaults(func=lazy("astrocpg.experiments.walk:_main", checks=[OBSTACLES, FAULT_TIMES, LIVE, VIDEO]))


def walk_bag(name: object) -> None:
    """walk's ``--bag``, checked while parsing: a ROS 2 bag's name under the one naming rule of
    every bag option (`astrocpg.ros.config.bag_format`, light)."""
    from ..ros.config import bag_format

    bag_format(name, "bag", writes=("ros2",), who="walk")


def network_file(path: object) -> None:
    """emulate's NETWORK, checked while parsing: a path, named as the argument (``NETWORK =
    ''``, as `astrocpg.emulate` names its ``network``), to a network file the chip can hold
    (`astrocpg.loihi.toml_io`, light: no numpy)."""
    from ..checks import check_path
    from ..loihi.toml_io import load_network

    load_network(check_path(path, "network", who="emulate"))


def add_placement(p: argparse.ArgumentParser) -> None:
    """Where a study's trials run: at most one of the three (checked by the library, in one
    line, not argparse's usage), shared by sweep and tune."""
    p.add_argument("--processes", type=count("processes", MAX_WORKERS),
                   help=f"local processes, at most {MAX_WORKERS} (default: one per core)")
    p.add_argument("--workers", type=count("workers", MAX_WORKERS),
                   help=f"run on a local Dask cluster of N workers (at most {MAX_WORKERS})")
    p.add_argument("--scheduler", help="run on an existing Dask cluster, tcp://HOST:PORT")


def sweep(sub: Subparsers) -> None:
    p = sub.add_parser("sweep", help="mean speed per input rate over trials (Fig. 6), and parameter studies")
    p.add_argument("--param", action=SWEPT_PARAM, default=[], metavar="KEY=LO:HI:STEP",
                   help="sweep a parameter of the set (dotted key, e.g. motor.coxa_delay=2:10:2, or KEY=a,b,c; "
                        "a list element as KEY[i], e.g. decoder.coxa_range[1]=0.2,0.3); repeatable, crossed as a grid")
    p.add_argument("--rates", default=SWEEP_RATES, action=RATES, help="input rates, Hz: LO:HI:STEP or r1,r2,...")
    p.add_argument("--trials", type=count("trials", MAX_TRIALS), default=10,
                   help=f"trials per grid cell, at most {MAX_TRIALS:,} walks in all")
    p.add_argument("--duration", type=seconds, default=60.0, help="seconds per trial")
    p.add_argument("--seed", type=seed, default=1, help="the study's seed; trial i: SeedSequence(seed).spawn(n)[i]")
    p.add_argument("--params", metavar="FILE", action=PARAMS,
                   help="the base parameter set: a TOML file or a shipped version (default: the package's)")
    add_placement(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--terrain", action=TERRAINS,
                   help=f"terrain(s) to cross with the grid, e.g. flat,rough:15, each {TERRAIN_FORMS} "
                        "(default: flat)")
    p.add_argument("--gait", action=GAITS, help="gait(s) to cross with the grid, e.g. tripod,tetrapod,wave (the multi-gait CPG; "
                                  "default: the paper's network)")
    p.add_argument("--senses", action=SENSES_AXIS,
                   help="senses to cross with the grid, e.g. off,on (a reflex list joined by +: elevator+heading; "
                        "default: off; " + doc("senses") + ")")
    p.add_argument("--out", default="results/sweep", help="output folder")
    p.set_defaults(func=lazy("astrocpg.experiments.sweep:_main", checks=[PLACEMENT, SWEPT_VALUES, SWEEP_SIZE]))


def tune(sub: Subparsers) -> None:
    p = sub.add_parser("tune", help="search parameters with Optuna (speed, progress, cost of transport, support), "
                                    "trials in parallel, resumable (" + doc("tune") + ")")
    p.add_argument("--param", action="append", default=[], metavar="KEY=LO:HI[:log]",
                   help="a parameter to search (dotted key, a list element as KEY[i], e.g. "
                        "decoder.coxa_range[1]=0.2:0.5); repeatable")
    p.add_argument("--objective", default="speed",
                   help="objective(s), comma-separated: speed, progress, cot, support, each optionally @RATE "
                        "(e.g. cot@35); several give a Pareto front")
    p.add_argument("--constraint", default="no_fall,three_feet,silence_5hz,let_go",
                   help="constraints every trial must meet (of no_fall, three_feet, silence_5hz, let_go), or none")
    p.add_argument("--trials", type=count("trials", MAX_TRIALS), default=40,
                   help=f"trials in the study, in all (their walks: at most {MAX_TRIALS:,})")
    p.add_argument("--rates", default="50", action=RATES, help="input rates of each trial's walks, Hz")
    p.add_argument("--terrain", action=TERRAINS,
                   help=f"terrain(s) of each trial's walks, e.g. flat,rough:15, each {TERRAIN_FORMS} "
                        "(default: flat)")
    p.add_argument("--gait", action=GAITS, help="gait(s) of each trial's walks (the multi-gait CPG; default: the paper's network)")
    p.add_argument("--seeds", type=count("seeds", MAX_TUNE_SEEDS), default=2,
                   help=f"walks per rate, terrain and gait in a trial, at most {MAX_TUNE_SEEDS:,}")
    p.add_argument("--duration", type=seconds, default=20.0, help="seconds per walk")
    p.add_argument("--heading", type=float, default=0.0, help="heading of the progress objective, degrees from +x")
    p.add_argument("--sampler", choices=("tpe", "cmaes", "nsga2"),
                   help="Optuna sampler (default: tpe for one objective, nsga2 for several)")
    p.add_argument("--batch", type=count("batch", MAX_BATCH), default=2,
                   help=f"trials asked and run at a time (at most {MAX_BATCH:,}); part of the tune's definition, "
                        "like the seed")
    p.add_argument("--population", type=count("population", MAX_POPULATION, lo=MIN_POPULATION), default=16,
                   help=f"NSGA-II's population, {MIN_POPULATION} to {MAX_POPULATION:,}")
    p.add_argument("--seed", type=seed, default=1, help="the tune's seed: the sampler's and every walk's")
    p.add_argument("--params", metavar="FILE", help="the base parameter set: a TOML file or a shipped version "
                                                    "(default: the package's)")
    p.add_argument("--storage", help="Optuna storage URL, sqlite:///FILE.db or postgresql://... "
                                     "(default: sqlite:///OUT/tune.db)")
    p.add_argument("--study-name", default="astrocpg-tune", help="the study's name in the storage")
    add_placement(p)
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--out", default="results/tune", help="output folder")
    p.set_defaults(func=lazy("astrocpg.experiments.tune.command:_main", checks=[PLACEMENT, GL]))


def approach(sub: Subparsers) -> None:
    p = sub.add_parser("approach", help="walk to targets by rate-coded distance and bearing")
    p.add_argument("--target", action=TARGET, required=True, metavar="X,Y",
                   help="a target in metres, e.g. --target 1.0,0.5 --target -0.3,0.8 (repeat for several, "
                        "visited in order)")
    p.add_argument("--radius", type=float, default=APPROACH_RADIUS_M, help="reach radius in metres")
    p.add_argument("--duration", type=seconds, default=APPROACH_DURATION_S, help="seconds of simulated time")
    p.add_argument("--terrain", default="flat", action=TERRAIN, help=TERRAIN_HELP)
    p.add_argument("--seed", type=seed, default=1, help="seed of the Poisson inputs (and of rough terrain)")
    p.add_argument("--gait", default="tripod", action=GAIT, help=", ".join(GAIT_CHOICES))
    p.add_argument("--params", metavar="FILE", action=PARAMS, help=PARAMS_HELP)
    p.add_argument("--out", required=True, help="output folder")
    p.add_argument("--video", action="store_true", help="also render video.mp4 offscreen")
    p.add_argument("--no-progress", action="store_true", help="no progress bar")
    p.add_argument("--senses", default="off", action=STEERED_SENSES, help=APPROACH_SENSES_HELP)
    p.add_argument("--obstacle", action=OBSTACLE, metavar="X,Y,R",
                   help="a cylinder at (X, Y) with radius R in m (repeatable); the danger loop drives the robot "
                        "away from it while the target draws it on; within "
                        f"{MAX_PLACE_M:g} m of the start and on the terrain, as the targets")
    p.set_defaults(func=lazy("astrocpg.experiments.approach:_main", checks=[OBSTACLES, VIDEO]))


def faults(sub: Subparsers) -> None:
    p = sub.add_parser("faults", help=f"the fault table of {doc('reliability')}: every fault kind on every leg or "
                                      "joint class, over seeds (faults.json, faults.md)")
    p.add_argument("--seeds", type=count("seeds", MAX_TRIALS), default=FAULT_TABLE_SEEDS,
                   help=f"seeds 1..N per condition, at most {MAX_TRIALS:,} walks in all")
    p.add_argument("--rate", type=rate, default=FAULT_TABLE_RATE_HZ, help="sensory Poisson rate, Hz")
    p.add_argument("--duration", type=seconds, default=FAULT_TABLE_DURATION_S, help="seconds per walk")
    p.add_argument("--workers", type=count("workers", MAX_WORKERS), default=FAULT_TABLE_WORKERS,
                   help=f"worker processes (at most {MAX_WORKERS})")
    p.add_argument("--only", help="only the conditions whose row name in faults.md (stuck coxa, baseline) or "
                   "faults_per_target.md (stuck LM_coxa) contains this")
    p.add_argument("--out", default="results/faults", help="output folder")
    p.set_defaults(func=lazy("astrocpg.experiments.faults:_cmd"))


def reproduce(sub: Subparsers) -> None:
    p = sub.add_parser("reproduce", help="run the paper's figures, check its claims, write report.html "
                                         "(exit status 1 when a claim fails)")
    p.add_argument("--out", required=True, help="output folder (reused parts are kept in OUT/parts)")
    p.add_argument("--quick", action="store_true", help="fewer seeds and trials (about 1-2 min on 2 cores)")
    p.add_argument("--workers", type=count("workers", MAX_WORKERS),
                   help=f"run Fig. 6's trials on a local Dask cluster of N workers (at most {MAX_WORKERS})")
    p.add_argument("--scheduler", help="run Fig. 6's trials on an existing Dask cluster, tcp://HOST:PORT")
    p.add_argument("--params", metavar="FILE", action=PARAMS, help=PARAMS_HELP)
    p.add_argument("--parts", help="only these parts, comma-separated (network, fig3, fig4, fig5, fig6, fig7, gaits, "
                                   "approach, senses)")
    p.add_argument("--senses", default="on", action=SENSES_ONE,
                   help="the reflexes the beyond-the-paper senses row compares with senses off: on (default), all "
                        "or a list such as elevator,heading; off: that row is not run (the paper's rows always "
                        "run the paper's network)")
    p.set_defaults(func=lazy("astrocpg.experiments.reproduce:_cmd", checks=[GL]))


#: Every experiment command, in the order `astrocpg --help` lists them.
REGISTERS = (emulate, network, burst, gait, walk, sweep, tune, approach, faults, reproduce)
