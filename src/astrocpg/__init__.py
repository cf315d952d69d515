"""astrocpg: the astrocyte-modulated spiking CPG of Polykretis, Tang and Michmizos
(ICONS 2020) on an emulated Loihi 1, driving a MuJoCo hexapod, with a ROS 1 interface."""

__version__ = "0.1.0"
