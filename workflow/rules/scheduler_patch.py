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

:func:`apply` replaces the method by one that schedules a timer only when none is pending. The
rate limit is still re-checked a timespan after any pass (a pending timer wakes the loop, and that
pass schedules the next one), so no wake-up the limit needs is lost; the jobs, their order and
their outputs are what Snakemake's own scheduler chooses. Upstream: snakemake/snakemake PR 3744
(open) reports the extra passes; this module goes when a pinned Snakemake has no chains.
"""

from __future__ import annotations

import threading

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
        with _guard(self):
            if getattr(self, "_hb_timer_pending", False):
                return
            self._hb_timer_pending = True

        def wake() -> None:
            with _guard(self):
                self._hb_timer_pending = False
            self._open_jobs.release()

        threading.Timer(delay, wake).start()

    setattr(_schedule_reevalutation, PATCHED, True)
    scheduler_class._schedule_reevalutation = _schedule_reevalutation
    return True


_GUARDS_LOCK = threading.Lock()


def _guard(scheduler) -> threading.Lock:
    """A lock of the scheduler's own for the pending flag (not its ``_lock``: the loop may hold
    that one when it schedules)."""
    with _GUARDS_LOCK:
        lock = scheduler.__dict__.get("_hb_timer_lock")
        if lock is None:
            lock = scheduler.__dict__["_hb_timer_lock"] = threading.Lock()
        return lock
