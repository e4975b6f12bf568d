"""One pending re-evaluation timer in Snakemake's scheduler, instead of one more per finished job.

Snakemake's command line always limits the job rate (``--max-jobs-per-timespan``, default
``100/1s``). With a limit set, every pass of ``JobScheduler.schedule``'s loop ends with
``_schedule_reevalutation(timespan)``: a ``threading.Timer`` that wakes the loop once more a
timespan later. That pass schedules the next timer, so every wake-up that is not a timer's (the
start, each finished job) starts a chain of passes, one per second, that never ends. After k
finished jobs, k chains run; every pass stats every input of every ready job
(``update_input_sizes``) and resets their params. Measured on this machine, `snakemake -c2
forensics` (about 300 ready jobs of about 40 inputs each, one pass 28 ms): 1 pass per second at
the start, 15 per second after 30 s, and the Snakemake process at about 93 % of a core for the
rest of the run (8.7 of the run's 33 core-minutes; README, "Forensic reproduction").

:func:`apply` replaces the method by one that starts a timer only when no pending timer of the
scheduler wakes the loop at or before the requested time. So one chain remains (a second's wake-up
is pending whenever a pass asks for the next), and a shorter request than the pending one (a rate
limit of 1 s while a 10 s queue-input wait is pending) still gets its own timer. The jobs, their
order and their outputs are what Snakemake's own scheduler chooses. A rate-limit re-check can come
later than unpatched, by at most one timespan: a pass that finds every slot taken while an earlier
pass' timer is pending waits for that timer and the timer of the pass it wakes. With the default
``100/1s`` and two cores the limit never binds. Upstream: snakemake/snakemake PR 3744 (open)
reports the extra passes; this module goes when a pinned Snakemake has no chains.
"""

from __future__ import annotations

import threading
import time

PATCHED = "_hybridbalance_one_pending_timer"


def apply(scheduler_class=None) -> bool:
    """Patch ``scheduler_class`` (default: Snakemake's ``JobScheduler``); False, and nothing
    changed, when it has no ``_schedule_reevalutation`` (a Snakemake this was not written for)."""
    if scheduler_class is None:
        from snakemake.scheduling.job_scheduler import JobScheduler as scheduler_class
    original = getattr(scheduler_class, "_schedule_reevalutation", None)
    if original is None:
        return False
    if getattr(original, PATCHED, False):
        return True

    def _schedule_reevalutation(self, delay) -> None:
        due = time.monotonic() + delay
        with _guard(self):
            pending = self.__dict__.setdefault("_hb_pending_timers", [])  # their due times
            if any(d <= due for d in pending):
                return
            pending.append(due)

        def wake() -> None:
            with _guard(self):  # before the release: the pass it wakes may ask for the next timer
                pending.remove(due)
            self._open_jobs.release()

        threading.Timer(delay, wake).start()

    setattr(_schedule_reevalutation, PATCHED, True)
    scheduler_class._schedule_reevalutation = _schedule_reevalutation
    return True


def _guard(scheduler) -> threading.Lock:
    """A lock of the scheduler's own for its pending timers (not its ``_lock``: the loop may hold
    that one when it schedules); ``dict.setdefault`` makes its creation atomic."""
    return scheduler.__dict__.setdefault("_hb_timer_lock", threading.Lock())
