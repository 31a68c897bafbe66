"""Shared helpers of the analyze / compare commands: read, simulate, sample."""

from __future__ import annotations

import argparse

from .profile import MachineProfile
from .profiles import DEFAULT


def add_machine_arguments(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--machine", metavar="P", default=None,
                        help="machine profile: a built-in name or a TOML file (default: the "
                             f"profile 'default', {DEFAULT}: these commands post nothing, so "
                             "there is no dialect to take it from)")
    parser.add_argument("--machine-set", metavar="KEY=VALUE", action="append", default=[],
                        help="override one profile key (repeatable), e.g. corner_tolerance_mm=0.005")


def profile_from_args(args: argparse.Namespace) -> MachineProfile:
    """The profile of ``analyze`` / ``compare``: ``postproc.sim.profiles.resolve_machine``
    with no dialect (the one default rule: ``--machine``, else ``default``)."""
    from .profiles import resolve_machine
    return resolve_machine(args.machine, tuple(args.machine_set), dialect=None, needed=True)


def simulate_files(args: argparse.Namespace, paths: list[str]):
    """The profile of ``args`` and ``(sim, trajectory, metrics)`` of each path, after
    checking ``args.plot``'s file type first (a bad ``--plot`` fails before the work)."""
    if getattr(args, "plot", None):
        from .plot import check_output
        check_output(args.plot)
    profile = profile_from_args(args)
    return profile, [simulate_file(p, profile) for p in paths]


def simulate_file(path: str, profile: MachineProfile, *, sample: bool = True):
    """``(sim, trajectory or None, metrics)`` for the program at ``path``."""
    from ..parse import read_program
    from . import simulate
    from .report import metrics

    prog = read_program(path)
    sim = simulate(prog.items, profile)
    traj = sim.trajectory() if sample else None
    return sim, traj, metrics(sim, traj, file=str(path))
