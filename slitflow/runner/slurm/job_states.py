"""What Slurm knows of a study's array tasks, merged with each case's own ``status.json``.

Three sources, the most current winning: the ``jobcomp/filetxt`` file and ``sacct`` (when the
cluster has them) for tasks that ended, then ``squeue`` while the controller still knows the
job. A task that the time limit, ``scancel`` or a node failure killed could not write its own
final status, so only Slurm can say ``timeout``; the next submission resumes such a case from
its last restart file.
"""

from __future__ import annotations

import re
import shutil
from pathlib import Path

from slitflow.folders import StudyFolder
from slitflow.runner.slurm import client
from slitflow.runner.slurm.records import read_jobs
from slitflow.runner.status import read_status

# Slurm job states -> (merged state shown by `slitflow status`, resubmittable)
ACTIVE = {"PENDING": "queued", "CONFIGURING": "queued", "REQUEUED": "queued",
          "REQUEUE_HOLD": "queued", "REQUEUE_FED": "queued", "RESIZING": "queued",
          "SUSPENDED": "suspended", "STOPPED": "suspended",
          "RUNNING": "running", "COMPLETING": "running", "SIGNALING": "running",
          "STAGE_OUT": "running"}
KILLED = {"TIMEOUT": "timeout", "CANCELLED": "cancelled", "NODE_FAIL": "node_fail",
          "PREEMPTED": "preempted", "BOOT_FAIL": "boot_fail", "DEADLINE": "deadline",
          "OUT_OF_MEMORY": "out_of_memory", "REVOKED": "cancelled"}
_KV = re.compile(r"(\w+)=(\S*)")


def _squeue(job_ids: list[str]) -> dict[tuple[str, int], dict]:
    """(array job id, task index) -> {state, reason} of every task the controller still knows."""
    if not job_ids:
        return {}
    res = client.run("squeue", "-h", "-r", "-t", "all", "-o", "%F|%K|%T|%r|%i")
    out = {}
    if res.returncode != 0:
        return out
    want = set(job_ids)
    for line in res.stdout.splitlines():
        parts = line.strip().split("|")
        if len(parts) < 5 or parts[0] not in want or not parts[1].isdigit():
            continue
        out[(parts[0], int(parts[1]))] = {"state": parts[2].split()[0].rstrip("+"),
                                          "reason": parts[3], "source": "squeue"}
    return out


def _config() -> dict[str, str]:
    res = client.run("scontrol", "show", "config")
    conf = {}
    for line in res.stdout.splitlines():
        if "=" in line:
            k, v = line.split("=", 1)
            conf[k.strip()] = v.strip()
    return conf


def _sacct(job_ids: list[str]) -> dict[tuple[str, int], dict]:
    res = client.run("sacct", "-n", "-P", "-X", "-j", ",".join(job_ids),
                     "--format=JobID,State,ExitCode")
    out = {}
    if res.returncode != 0:
        return out
    for line in res.stdout.splitlines():
        parts = line.split("|")
        m = re.match(r"^(\d+)_(\d+)$", parts[0]) if parts else None
        if m and len(parts) >= 2:
            out[(m.group(1), int(m.group(2)))] = {"state": parts[1].split()[0].rstrip("+"),
                                                  "exit_code": parts[2] if len(parts) > 2
                                                  else None, "source": "sacct"}
    return out


def _jobcomp(path: Path, job_ids: list[str]) -> dict[tuple[str, int], dict]:
    """Final task states from a ``jobcomp/filetxt`` file (``sacct -c`` mislabels array tasks)."""
    want = set(job_ids)
    out = {}
    try:
        text = Path(path).read_text(errors="replace")
    except OSError:
        return out
    for line in text.splitlines():
        kv = dict(_KV.findall(line))
        aj, at = kv.get("ArrayJobId"), kv.get("ArrayTaskId")
        if aj in want and at and at.isdigit():
            out[(aj, int(at))] = {"state": kv.get("JobState", "?"),
                                  "exit_code": kv.get("ExitCode"), "source": "jobcomp"}
    return out


def slurm_states(job_ids: list[str]) -> dict[tuple[str, int], dict]:
    """What Slurm knows of the tasks of these array jobs, the most current source winning."""
    if not job_ids or shutil.which("squeue") is None:
        return {}
    final: dict[tuple[str, int], dict] = {}
    conf = _config()
    if conf.get("JobCompType") == "jobcomp/filetxt" and conf.get("JobCompLoc"):
        final.update(_jobcomp(Path(conf["JobCompLoc"]), job_ids))
    if conf.get("AccountingStorageType", "accounting_storage/none") not in (
            "accounting_storage/none", ""):
        final.update(_sacct(job_ids))
    live = _squeue(job_ids)
    for key, st in live.items():
        # squeue first says COMPLETED/TIMEOUT while sacct lags: take the final state it shows
        final[key] = st
    return final


def merge(status: dict | None, slurm: dict | None) -> str:
    """The state `slitflow status` shows for a case: its status.json state, unless Slurm knows
    better (queued, running, or killed by the time limit, scancel, a node failure)."""
    own = status["state"] if status else "pending"
    if not slurm:
        return own
    s = slurm["state"]
    if s in ACTIVE:
        return ACTIVE[s]
    if own == "done":
        return "done"
    if s in KILLED:
        return KILLED[s]
    if s == "FAILED" and own in ("pending", "running"):
        return "failed"
    return own if own != "running" else "pending"  # the task ended: nobody is running it


def query(study_dir: Path) -> dict[str, dict]:
    """Per case id of every case ever submitted: its last submission's job, Slurm's state and
    the merged state. Cases never submitted to Slurm are absent."""
    study_dir = Path(study_dir)
    jobs = [j for j in read_jobs(study_dir) if j.get("job_id")]
    if not jobs:
        return {}
    last: dict[str, tuple[str, int, dict]] = {}
    for j in jobs:
        for i, cid in enumerate(j["cases"]):
            last[cid] = (str(j["job_id"]), i, j)
    states = slurm_states(sorted({str(j["job_id"]) for j in jobs}))
    study = StudyFolder(study_dir)
    folders = study.folders_by_id()
    out = {}
    for cid, (job_id, i, j) in last.items():
        st = read_status((folders.get(cid) or study.folder({"id": cid})).path)
        sl = states.get((job_id, i))
        out[cid] = {"id": cid, "job": f"{job_id}_{i}", "submission": j.get("n"),
                    "slurm_state": sl["state"] if sl else None,
                    "slurm_reason": (sl or {}).get("reason"),
                    "state": merge(st, sl), "status_state": st["state"] if st else None}
    return out


def status_overlay(study_dir: Path) -> dict[str, dict]:
    """For ``slitflow status``: {case id: {"state": merged, "job": "123_4", "slurm_state": ...}}
    for the cases submitted to Slurm; {} (and no Slurm command run) for a study never
    submitted, so a local-only study costs nothing."""
    return query(study_dir)
