"""The Slurm backend: a study's selected, not-done cases as one Slurm job array.

Nothing of ours keeps running: Slurm schedules, and every array task runs the same per-case
runner as the local backend (``python -m slitflow.runner.case_runner CASE_DIR``), so status
files, logs, resume from restart files and the halt criterion behave the same. Everything is
written into the study folder before submission, so it can be read, and submitted again by hand:

```
runs/<study>/slurm/
  array_<n>.sh      the job script of submission n (sbatch it again to retry by hand)
  cases_<n>.txt     array index -> case id -> case folder, one line per task
  jobs.json         every submission: n, job id, cases, time, options, command
  logs/<jobid>_<index>.out   each task's stdout/stderr (the case's own run.log is in its folder)
```

:func:`query` merges each case's ``status.json`` with what Slurm says (``squeue`` while the job
is known to the controller, then ``sacct`` when accounting is configured, or the
``jobcomp/filetxt`` file), so a task killed by the time limit reads ``timeout``; the next
submission picks the case up again and the runner resumes it from its last restart file.
"""

from __future__ import annotations

import argparse
import fnmatch
import json
import re
import shlex
import shutil
import subprocess
import sys
from pathlib import Path

from slitflow.errors import SlitflowError
from slitflow.runner.lock import StudyLock
from slitflow.runner.plan import plan, select_cases
from slitflow.runner.status import atomic_write_text, now, read_status
from slitflow.study.manifest import load_manifest

SUBDIR = "slurm"
JOBS = "jobs.json"
_TIME = re.compile(r"^(\d+-)?\d+(:\d{1,2}){0,2}$|^\d+-\d+$")

# Slurm job states -> (merged state shown by `slitflow status`, resubmittable)
ACTIVE = {"PENDING": "queued", "CONFIGURING": "queued", "REQUEUED": "queued",
          "REQUEUE_HOLD": "queued", "REQUEUE_FED": "queued", "RESIZING": "queued",
          "SUSPENDED": "suspended", "STOPPED": "suspended",
          "RUNNING": "running", "COMPLETING": "running", "SIGNALING": "running",
          "STAGE_OUT": "running"}
KILLED = {"TIMEOUT": "timeout", "CANCELLED": "cancelled", "NODE_FAIL": "node_fail",
          "PREEMPTED": "preempted", "BOOT_FAIL": "boot_fail", "DEADLINE": "deadline",
          "OUT_OF_MEMORY": "out_of_memory", "REVOKED": "cancelled"}


# --------------------------------------------------------------------------- Slurm commands

def _tool(name: str) -> str:
    exe = shutil.which(name)
    if exe is None:
        raise SlitflowError(f"Slurm is not installed: {name} not found on PATH")
    return exe


def _slurm(*cmd: str, timeout: float = 60) -> subprocess.CompletedProcess:
    try:
        return subprocess.run([_tool(cmd[0]), *cmd[1:]], capture_output=True, text=True,
                              timeout=timeout, stdin=subprocess.DEVNULL)
    except subprocess.TimeoutExpired:
        raise SlitflowError(f"{cmd[0]} did not answer within {timeout:g} s: is slurmctld "
                        f"reachable?") from None


def check_partition(partition: str) -> None:
    """SlitflowError unless ``partition`` exists on the cluster (asked with ``sinfo``)."""
    res = _slurm("sinfo", "-h", "-o", "%P")
    if res.returncode != 0:
        raise SlitflowError(f"sinfo failed: {res.stderr.strip() or res.stdout.strip()} "
                        f"(is slurmctld running and SLURM_CONF right?)")
    known = [p.rstrip("*") for p in res.stdout.split()]
    if partition not in known:
        raise SlitflowError(f"Slurm partition '{partition}' does not exist "
                        f"(partitions: {', '.join(known) or 'none'})")


# --------------------------------------------------------------------------- the job script

def slurm_dir(study_dir: Path) -> Path:
    return Path(study_dir) / SUBDIR


def read_jobs(study_dir: Path) -> list[dict]:
    try:
        data = json.loads((slurm_dir(study_dir) / JOBS).read_text())
    except (OSError, ValueError):
        return []
    return data if isinstance(data, list) else []


def _write_jobs(study_dir: Path, jobs: list[dict]) -> None:
    atomic_write_text(slurm_dir(study_dir) / JOBS, json.dumps(jobs, indent=2) + "\n")


def _sbatch_line(arg: str) -> str:
    if not arg.startswith("-") or any(ch in arg for ch in "\n\r#"):
        raise SlitflowError(f"--sbatch-arg {arg!r}: expected one sbatch option such as "
                        f"--mem=4G or --account=proj (no newline or '#')")
    return f"#SBATCH {arg}"


def render_script(study_dir: Path, n: int, cases: list[dict], *, partition: str | None = None,
                  time: str | None = None, np: int = 1, max_parallel: int | None = None,
                  sbatch_args: list[str] | tuple[str, ...] = (), fresh: bool = False,
                  case_timeout: float | None = None, python: str | None = None,
                  job_name: str | None = None) -> str:
    """The bash job script of submission ``n``: one array task per line of ``cases_<n>.txt``."""
    study_dir = Path(study_dir).resolve()
    sdir = study_dir / SUBDIR
    python = python or sys.executable
    name = job_name or f"slitflow-{study_dir.name}"
    array = f"0-{len(cases) - 1}" + (f"%{max_parallel}" if max_parallel else "")
    head = [
        "#!/bin/bash",
        f"# slitflow study {name.removeprefix('slitflow-')}: submission {n}, "
        f"{len(cases)} case(s), written {now()}",
        f"# Array task i runs the case on line i of cases_{n}.txt (index, case id, folder).",
        "# Submit again by hand with: sbatch " + shlex.quote(str(sdir / f"array_{n}.sh")),
        "# (a task whose case is already done exits at once; the others resume from their",
        "#  last restart file). `slitflow run --backend slurm` submits only the cases not done.",
        _sbatch_line("--job-name=" + re.sub(r"[^A-Za-z0-9_.+-]", "_", name)),
        _sbatch_line(f"--array={array}"),
        _sbatch_line("--nodes=1"),
        _sbatch_line(f"--ntasks={np}"),
        _sbatch_line("--cpus-per-task=1"),
        _sbatch_line("--chdir=" + str(study_dir)),
        _sbatch_line("--output=" + str(sdir / "logs" / "%A_%a.out")),
    ]
    for p in (str(study_dir), str(sdir)):
        if any(ch.isspace() for ch in p):
            raise SlitflowError(f"{p}: Slurm's #SBATCH lines cannot hold a path with spaces; "
                            f"move the study to a path without them")
    if partition:
        head.append(_sbatch_line(f"--partition={partition}"))
    if time:
        head.append(_sbatch_line(f"--time={time}"))
    head += [_sbatch_line(a) for a in sbatch_args]
    runner = ["\"$PYTHON\"", "-m", "slitflow.runner.case_runner", "\"$CASE_DIR\"",
              "--np", str(int(np))]
    if fresh:
        runner.append("--fresh")
    if case_timeout:
        runner += ["--timeout", repr(float(case_timeout))]
    skip_done = "" if fresh else (
        'if "$PYTHON" -c \'import sys; from slitflow.runner.status import read_status; '
        's = read_status(sys.argv[1]); sys.exit(0 if s and s["state"] == "done" else 1)\' '
        '"$CASE_DIR"; then\n'
        '    echo "slitflow: case $CASE_ID is already done"\n'
        '    exit 0\n'
        'fi\n')
    body = f"""
set -u
PYTHON={shlex.quote(python)}
STUDY={shlex.quote(str(study_dir))}
CASES={shlex.quote(str(sdir / f"cases_{n}.txt"))}
TASK="${{SLURM_ARRAY_TASK_ID:?not a Slurm array task}}"
read -r _ CASE_ID CASE_REL < <(awk -v i="$TASK" '$1 == i {{print; exit}}' "$CASES")
if [ -z "${{CASE_ID:-}}" ]; then
    echo "slitflow: no line for array index $TASK in $CASES" >&2
    exit 2
fi
CASE_DIR="$STUDY/$CASE_REL"
echo "slitflow: job ${{SLURM_ARRAY_JOB_ID:-?}}_$TASK case $CASE_ID on $(hostname) at $(date -Is)"
{skip_done}
# Slurm's time limit or scancel sends SIGTERM: the runner stops LIGGGHTS and leaves the case
# resumable from its last restart file; the next submission continues it.
exec {" ".join(runner)}
"""
    return "\n".join(head) + "\n" + body


def cases_table(cases: list[dict]) -> str:
    return "".join(f"{i}\t{c['id']}\t{c.get('dir', c['id'])}\n" for i, c in enumerate(cases))


def read_cases_table(path: Path) -> dict[int, str]:
    out = {}
    try:
        for line in Path(path).read_text().splitlines():
            parts = line.split("\t")
            if len(parts) >= 2 and parts[0].isdigit():
                out[int(parts[0])] = parts[1]
    except OSError:
        pass
    return out


# --------------------------------------------------------------------------- querying Slurm

def _squeue(job_ids: list[str]) -> dict[tuple[str, int], dict]:
    """(array job id, task index) -> {state, reason} of every task the controller still knows."""
    if not job_ids:
        return {}
    res = _slurm("squeue", "-h", "-r", "-t", "all", "-o", "%F|%K|%T|%r|%i")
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
    res = _slurm("scontrol", "show", "config")
    conf = {}
    for line in res.stdout.splitlines():
        if "=" in line:
            k, v = line.split("=", 1)
            conf[k.strip()] = v.strip()
    return conf


def _sacct(job_ids: list[str]) -> dict[tuple[str, int], dict]:
    res = _slurm("sacct", "-n", "-P", "-X", "-j", ",".join(job_ids),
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


_KV = re.compile(r"(\w+)=(\S*)")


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
    study = load_manifest(study_dir)
    dirs = {c["id"]: c.get("dir", c["id"]) for c in study.get("cases", [])}
    out = {}
    for cid, (job_id, i, j) in last.items():
        st = read_status(study_dir / dirs.get(cid, cid))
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


# --------------------------------------------------------------------------- submit / cancel

def _active(study_dir: Path) -> set[str]:
    return {cid for cid, q in query(study_dir).items()
            if q["slurm_state"] in ACTIVE}


def submit(study_dir: Path, *, cases: list[str] | None = None,
           filters: list[str] | None = None, partition: str | None = None,
           time: str | None = None, np: int = 1, max_parallel: int | None = None,
           sbatch_args: list[str] | tuple[str, ...] = (), retry_failed: bool = False,
           force: bool = False, case_timeout: float | None = None,
           dry_run: bool = False) -> dict:
    """Write the job script and cases file of the selected, not-done cases and ``sbatch`` it
    (not with ``dry_run``). Returns the submission record (``job_id`` None for a dry run)."""
    study_dir = Path(study_dir).resolve()
    study = load_manifest(study_dir)
    if np < 1:
        raise SlitflowError("--np must be at least 1")
    if max_parallel is not None and max_parallel < 1:
        raise SlitflowError("--max-parallel must be at least 1")
    if time is not None and not _TIME.match(time):
        raise SlitflowError(f"--time {time}: expected minutes, MM:SS, HH:MM:SS, D-HH or "
                        f"D-HH:MM:SS")
    for a in sbatch_args:
        _sbatch_line(a)
    have_slurm = shutil.which("sbatch") is not None
    if not dry_run:
        _tool("sbatch")
    if partition and have_slurm:
        check_partition(partition)
    selected = select_cases(study, cases, filters)
    if not selected:
        raise SlitflowError("no case matches the selection")
    with StudyLock(study_dir):  # not while a local `slitflow run` works on the study
        return _submit(study_dir, study, selected, partition=partition, time=time, np=np,
                       max_parallel=max_parallel, sbatch_args=sbatch_args,
                       retry_failed=retry_failed, force=force, case_timeout=case_timeout,
                       dry_run=dry_run, have_slurm=have_slurm)


def _submit(study_dir: Path, study: dict, selected: list[dict], *, partition, time, np,
            max_parallel, sbatch_args, retry_failed, force, case_timeout, dry_run,
            have_slurm) -> dict:
    queried = query(study_dir) if have_slurm else {}
    busy = {cid for cid, q in queried.items() if q["slurm_state"] in ACTIVE}
    todo, skipped = plan(study_dir, selected, retry_failed, force)
    # a case Slurm killed (time limit, scancel, node failure) is resumable, whatever the
    # runner managed to write before the SIGKILL
    for c, state in list(skipped):
        q = queried.get(c["id"])
        if state == "failed" and q and q["slurm_state"] in KILLED:
            todo.append(c)
            skipped.remove((c, state))
    order = {c["id"]: k for k, c in enumerate(study.get("cases", []))}
    todo.sort(key=lambda c: order.get(c["id"], 0))
    queued = [c for c in todo if c["id"] in busy]
    todo = [c for c in todo if c["id"] not in busy]
    record = {"n": None, "job_id": None, "cases": [c["id"] for c in todo],
              "skipped": {c["id"]: s for c, s in skipped} | {c["id"]: "queued/running in Slurm"
                                                             for c in queued}}
    if not todo:
        record["message"] = "nothing to submit: every selected case is done or in Slurm"
        return record
    jobs = read_jobs(study_dir)
    n = max([int(j.get("n", 0)) for j in jobs] + [0]) + 1
    sdir = slurm_dir(study_dir)
    (sdir / "logs").mkdir(parents=True, exist_ok=True)
    script = sdir / f"array_{n}.sh"
    table = sdir / f"cases_{n}.txt"
    atomic_write_text(table, cases_table(todo))
    atomic_write_text(script, render_script(
        study_dir, n, todo, partition=partition, time=time, np=np, max_parallel=max_parallel,
        sbatch_args=sbatch_args, fresh=force, case_timeout=case_timeout,
        job_name=f"slitflow-{study.get('name', study_dir.name)}"))
    script.chmod(0o755)
    cmd = ["sbatch", "--parsable", str(script)]
    record.update(n=n, script=str(script), cases_file=str(table), submitted=now(),
                  command=cmd, args={"partition": partition, "time": time, "np": np,
                                     "max_parallel": max_parallel,
                                     "sbatch_args": list(sbatch_args), "force": force,
                                     "retry_failed": retry_failed})
    if dry_run:
        record["message"] = f"dry run: wrote {script} (submit it with: sbatch {script})"
        return record
    res = _slurm(*cmd)
    if res.returncode != 0:
        raise SlitflowError(f"sbatch refused {script}: "
                        f"{(res.stderr or res.stdout).strip().splitlines()[-1:] or '?'}")
    job_id = res.stdout.strip().split(";")[0]
    if not job_id.isdigit():
        raise SlitflowError(f"sbatch printed no job id: {res.stdout.strip()!r}")
    record["job_id"] = job_id
    _write_jobs(study_dir, jobs + [{k: v for k, v in record.items() if k != "skipped"}])
    record["message"] = (f"submitted job array {job_id} ({len(todo)} task(s)): {script}")
    return record


def cancel(study_dir: Path, cases: list[str] | None = None) -> list[str]:
    """``scancel`` the study's array tasks that are still queued or running (only those of
    ``cases`` when given). Returns the task ids cancelled (``123_4``)."""
    study_dir = Path(study_dir)
    load_manifest(study_dir)
    jobs = [j for j in read_jobs(study_dir) if j.get("job_id")]
    if not jobs:
        raise SlitflowError(f"{study_dir}: no Slurm job recorded for this study "
                        f"(slurm/{JOBS}); a local `slitflow run` is stopped with Ctrl-C")
    _tool("scancel")
    q = query(study_dir)
    if cases:
        unknown = [c for c in cases if not any(fnmatch.fnmatchcase(i, c) for i in q)]
        if unknown:
            raise SlitflowError(f"--case {', '.join(unknown)}: not submitted to Slurm")
    targets = [v["job"] for cid, v in q.items() if v["slurm_state"] in ACTIVE
               and (not cases or any(fnmatch.fnmatchcase(cid, c) for c in cases))]
    if not targets:
        return []
    if cases:
        res = _slurm("scancel", *targets)
    else:  # whole arrays: also catches tasks squeue has not split out of a pending array yet
        res = _slurm("scancel", *sorted({t.split("_")[0] for t in targets}))
    if res.returncode != 0:
        raise SlitflowError(f"scancel failed: {res.stderr.strip()}")
    return targets


# --------------------------------------------------------------------------- CLI glue

def add_arguments(p: argparse.ArgumentParser) -> None:
    """The Slurm-only options of ``slitflow run`` (the shared --np, --case, --filter,
    --retry-failed, --force, --timeout belong to the run parser)."""
    p.add_argument("--backend", choices=("local", "slurm"), default="local",
                   help="where to run: this machine (default) or a Slurm job array")
    g = p.add_argument_group("Slurm backend (--backend slurm)")
    g.add_argument("--partition", help="Slurm partition (default: the cluster's default)")
    g.add_argument("--time", metavar="HH:MM:SS",
                   help="time limit per case (array task); a task over it resumes on the "
                        "next submission")
    g.add_argument("--max-parallel", type=int, metavar="M",
                   help="at most M array tasks at a time (the %%M throttle)")
    g.add_argument("--sbatch-arg", action="append", default=[], metavar="OPT",
                   help="extra sbatch option written into the script, e.g. "
                        "--sbatch-arg=--account=proj (repeat)")
    g.add_argument("--dry-run", action="store_true",
                   help="write the job script and cases file without submitting")


def run_args(args: argparse.Namespace) -> int:
    """``slitflow run --backend slurm``: submit and print what was done."""
    rec = submit(args.study_dir, cases=getattr(args, "case", None),
                 filters=getattr(args, "filter", None), partition=args.partition,
                 time=args.time, np=args.np, max_parallel=args.max_parallel,
                 sbatch_args=args.sbatch_arg, retry_failed=getattr(args, "retry_failed", False),
                 force=getattr(args, "force", False),
                 case_timeout=getattr(args, "timeout", None), dry_run=args.dry_run)
    for cid, why in rec.get("skipped", {}).items():
        print(f"  skip {cid}: {why}")
    if rec["cases"] and rec.get("cases_file"):
        print(f"{len(rec['cases'])} case(s): {', '.join(rec['cases'])}")
    print(rec["message"])
    return 0
