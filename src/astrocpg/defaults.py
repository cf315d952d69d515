"""The defaults a user sees in ``--help``, each written once: the protocols and commands use them.

A leaf module (it imports nothing), so that `astrocpg --help`, a command's ``--help`` and
an argument error are answered without loading numpy, numba or MuJoCo; the modules that
run the protocols (`astrocpg.cpg.schedule`, `astrocpg.experiments.gait`, ...) import
their defaults from here.
"""

from __future__ import annotations

#: The paper's Fig. 5 protocol: 5 Hz noise, then 20, 30 and 45 Hz, 20 s each (plus a return to 20 Hz).
FIG5_SCHEDULE = "0:5,20:20,40:30,60:45,80:20"
FIG5_DURATION_S = 100.0
#: The paper's Fig. 3 protocol on one bursting neuron: 5, 40 and 5 Hz over this many seconds.
FIG3_DURATION_S = 4.0
#: The terrains every --terrain takes (`astrocpg.robot.terrain.Terrain.parse`; docs/terrain.md).
TERRAIN_FORMS = "flat, rough:H_MM, slope:DEG, bank:DEG or steps:H_MM"
#: Gaits a command may select; ``auto`` picks one from the drive rate.
GAIT_CHOICES: tuple[str, ...] = ("tripod", "tetrapod", "wave", "auto")
#: `astrocpg gait`: two gait cycles at 20 Hz plus the start-up; the longest run (its probes
#: of 32 spike trains take about 1 GB per hour of 1 ms steps).
GAIT_DURATION_S = 3.0
GAIT_MAX_DURATION_S = 3600.0
#: `astrocpg burst`: the longest run (the Fig. 3 protocol, its last rate held for the rest).
BURST_MAX_DURATION_S = 600.0
#: `astrocpg approach`: a target counts as reached within this distance (m); the run's length.
APPROACH_RADIUS_M = 0.15
APPROACH_DURATION_S = 120.0
#: `astrocpg sweep`: the paper's Fig. 6 rates (Hz), LO:HI:STEP.
SWEEP_RATES = "20:50:5"
#: ROS: the topic namespace, and the rate the CPG node holds until the first one arrives
#: (the paper's sensory noise level, which does not make the robot walk).
ROS_NS = "/hexapod"
ROS_INITIAL_RATE_HZ = 5.0
#: ROS: seconds a lockstep node waits for its peer to connect (both ways) and send its first
#: tick, before the per-tick timeout applies. Starting a node (the CPG node compiles its
#: network first) can take several seconds on a loaded machine.
ROS_STARTUP_GRACE_S = 30.0
#: `astrocpg faults`, the fault table of docs/reliability.md: seeds 1..N, input rate (Hz),
#: seconds per walk, worker processes.
FAULT_TABLE_SEEDS = 10
FAULT_TABLE_RATE_HZ = 30.0
FAULT_TABLE_DURATION_S = 25.0
FAULT_TABLE_WORKERS = 2
