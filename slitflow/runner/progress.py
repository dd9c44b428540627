"""What a researcher sees while a study runs: one live table (rich), one line per event and a
periodic summary (``--plain``, for batch logs), or only the final summary (``--quiet``).

Workers call :meth:`Progress.update` from their threads with the case-runner's progress dicts
(``id``, ``state``, ``step``, ``target_step``, ``sim_time``, ``target_time``, ``steps_per_s``,
``eta_s``); the display only reads that state, so it can never slow LIGGGHTS down.
"""

from __future__ import annotations

import sys
import threading
import time


def hms(seconds: float | None) -> str:
    if seconds is None:
        return "-"
    s = int(round(seconds))
    return f"{s // 3600}:{s // 60 % 60:02d}:{s % 60:02d}"


def silence_stream(stream) -> None:
    """Point ``stream``'s file descriptor at /dev/null, so that the interpreter's own flush at
    exit does not fail on the closed pipe either (Python docs, "Note on SIGPIPE")."""
    import os

    try:
        devnull = os.open(os.devnull, os.O_WRONLY)
        os.dup2(devnull, stream.fileno())
    except (OSError, ValueError, AttributeError):
        pass


#: One line at a time on the shared streams: ``print`` writes the text and the newline as two
#: writes, so two worker threads printing at once would join their lines.
_SAY = threading.Lock()


def say(line: str, stream=None) -> bool:
    """Print ``line`` whole (one write, under a lock shared by every thread); False (and the
    stream silenced) if its reader has gone."""
    stream = stream or sys.stdout
    try:
        with _SAY:
            stream.write(line + "\n")
            stream.flush()
        return True
    except BrokenPipeError:
        silence_stream(stream)
        return False


class Progress:
    def __init__(self, ids: list[str], mode: str = "live", interval: float = 30.0,
                 stream=None, already: dict[str, str] | None = None):
        self.mode, self.interval = mode, interval
        self.stream = stream or sys.stdout
        self.cases = {i: {"id": i, "state": "queued"} for i in ids}
        self.already = already or {}
        self.lock = threading.Lock()
        self.t0 = time.monotonic()
        self._last_plain = time.monotonic()
        self._live = None

    # ---- lifecycle -----------------------------------------------------------------------
    def __enter__(self):
        if self.mode == "live":
            from rich.console import Console
            from rich.live import Live

            self._live = Live(self._table(), console=Console(file=self.stream),
                              refresh_per_second=2, get_renderable=self._table)
            self._live.__enter__()
        return self

    def __exit__(self, *exc):
        if self._live is not None:
            self._live.__exit__(*exc)
            self._live = None

    # ---- updates from the workers --------------------------------------------------------
    def update(self, info: dict) -> None:
        with self.lock:
            cur = self.cases.setdefault(info["id"], {"id": info["id"]})
            before = cur.get("state")
            cur.update(info)
            state = cur.get("state")
        if self.mode == "plain":
            if state != before:
                self._print_event(cur)
            if time.monotonic() - self._last_plain >= self.interval:
                self._last_plain = time.monotonic()
                self._print_running()

    def note(self, line: str) -> None:
        """A one-line message from a worker (e.g. a case archived), time-stamped; above the
        live table, or as a plain line; nothing when quiet."""
        line = f"[{hms(time.monotonic() - self.t0)}] {line}"
        if self._live is not None:
            self._live.console.print(line, markup=False, highlight=False)
        else:
            self._emit(line)

    def counts(self) -> dict[str, int]:
        out = {"queued": 0, "running": 0, "done": 0, "failed": 0, "pending": 0}
        for c in self.cases.values():
            out[c.get("state", "queued")] = out.get(c.get("state", "queued"), 0) + 1
        return out

    def _line(self, c: dict) -> str:
        pct = 100.0 * c.get("step", 0) / c["target_step"] if c.get("target_step") else 0.0
        return (f"{c['id']}: t={c.get('sim_time', 0.0):.3f}/{c.get('target_time', 0.0):.3f} s "
                f"({pct:.0f}%) {c.get('steps_per_s', 0.0):.0f} steps/s "
                f"eta {hms(c.get('eta_s'))}")

    def _print_event(self, c: dict) -> None:
        stamp = hms(time.monotonic() - self.t0)
        state = c.get("state")
        extra = f" ({c['reason']})" if c.get("reason") else ""
        if c.get("error") and state == "failed":
            extra += f": {c['error']}"
        self._emit(f"[{stamp}] {c['id']} {state}{extra}")

    def _print_running(self) -> None:
        with self.lock:
            n = self.counts()
            running = [c for c in self.cases.values() if c.get("state") == "running"]
        self._emit(f"[{hms(time.monotonic() - self.t0)}] done {n['done']} running "
                   f"{n['running']} failed {n['failed']} queued {n['queued']}")
        for c in running:
            self._emit("    " + self._line(c))

    def _emit(self, line: str) -> None:
        """Print one line; if the reader has gone (``slitflow run ... | head``), stop printing
        rather than stop the run: the cases go on and keep their status files."""
        if self.mode != "quiet" and not say(line, self.stream):
            self.mode = "quiet"

    def _table(self):
        from rich.table import Table

        with self.lock:
            n = self.counts()
            rows = list(self.cases.values())
        t = Table(title=f"slitflow run: done {n['done']}  running {n['running']}  "
                        f"failed {n['failed']}  queued {n['queued']}  "
                        f"(skipped {len(self.already)})  {hms(time.monotonic() - self.t0)}",
                  title_justify="left")
        for col in ("case", "state", "sim time [s]", "progress", "steps/s", "ETA"):
            t.add_column(col)
        for c in rows:
            if c.get("state") == "running" and c.get("target_step"):
                pct = 100.0 * c.get("step", 0) / c["target_step"]
                t.add_row(c["id"], "running",
                          f"{c.get('sim_time', 0):.3f} / {c.get('target_time', 0):.3f}",
                          f"{pct:5.1f}%", f"{c.get('steps_per_s', 0):.0f}", hms(c.get("eta_s")))
            else:
                st = c.get("state", "queued")
                if c.get("reason"):
                    st += f" ({c['reason']})"
                t.add_row(c["id"], st, "", "", "", "")
        return t
