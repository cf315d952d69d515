"""Registers each experiment module's subcommand; every module exposes ``register(sub)``."""

from __future__ import annotations

import argparse
import importlib

#: Experiment modules, each with ``register(subparsers)``; one per paper figure or tool.
MODULES = ("network_summary", "burst", "gait", "walk", "sweep")


def add_experiment_commands(sub: argparse._SubParsersAction) -> None:
    for name in MODULES:
        try:
            mod = importlib.import_module(f"{__package__}.{name}")
        except ModuleNotFoundError as e:
            if e.name == f"{__package__}.{name}":
                continue  # not written yet
            raise
        mod.register(sub)
