"""Slurm's client programs (sbatch, squeue, sacct, scontrol, sinfo, scancel), run the one way.

Every call has a timeout and no standard input, so a controller that does not answer turns into
a one-line error instead of a hung ``slitflow`` command, and a missing Slurm installation says
which program is missing.
"""

from __future__ import annotations

import shutil
import subprocess

from slitflow.errors import SlitflowError


def tool(name: str) -> str:
    """The path of Slurm's program ``name``; SlitflowError when it is not on PATH."""
    exe = shutil.which(name)
    if exe is None:
        raise SlitflowError(f"Slurm is not installed: {name} not found on PATH")
    return exe


def run(*cmd: str, timeout: float = 60) -> subprocess.CompletedProcess:
    """Run one Slurm command and capture its output; the caller judges the exit code."""
    try:
        return subprocess.run([tool(cmd[0]), *cmd[1:]], capture_output=True, text=True,
                              timeout=timeout, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise SlitflowError(f"{cmd[0]} did not answer within {timeout:g} s: is slurmctld "
                            f"reachable?") from None


def check_partition(partition: str) -> None:
    """SlitflowError unless ``partition`` exists on the cluster (asked with ``sinfo``)."""
    res = run("sinfo", "-h", "-o", "%P")
    if res.returncode != 0:
        raise SlitflowError(f"sinfo failed: {res.stderr.strip() or res.stdout.strip()} "
                            f"(is slurmctld running and SLURM_CONF right?)")
    known = [p.rstrip("*") for p in res.stdout.split()]
    if partition not in known:
        raise SlitflowError(f"Slurm partition '{partition}' does not exist "
                            f"(partitions: {', '.join(known) or 'none'})")
