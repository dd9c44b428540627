"""The Slurm backend: a study's selected, not-done cases as one Slurm job array.

Nothing of ours keeps running: Slurm schedules, and every array task runs the same per-case
runner as the local backend, so status files, logs, resume from restart files and the halt
criterion behave the same. Everything is written into the study folder before submission, so
it can be read, and submitted again by hand:

```
runs/<study>/slurm/
  array_<n>.sh      the job script of submission n (sbatch it again to retry by hand)
  cases_<n>.txt     array index -> case id -> case folder, one line per task
  jobs.json         every submission: n, job id, cases, time, options, command
  logs/<jobid>_<index>.out   each task's stdout/stderr (the case's own run.log is in its folder)
```

One module per job: :mod:`.client` runs Slurm's programs, :mod:`.records` reads and writes
``slurm/``, :mod:`.job_script` renders the job script, :mod:`.job_states` asks Slurm what became
of the tasks, :mod:`.submit` and :mod:`.cancel` act, :mod:`.backend` is ``slitflow run``'s side.
Importing the package itself loads only what ``slitflow status`` and ``slitflow cancel`` need.
"""

from slitflow.runner.slurm.cancel import cancel
from slitflow.runner.slurm.job_states import query, status_overlay

__all__ = ["cancel", "query", "status_overlay"]
