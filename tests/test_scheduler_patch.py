"""workflow/rules/scheduler_patch.py: at most one pending re-evaluation timer per scheduler, each
still waking the loop once; the pinned Snakemake has the method it replaces."""

from __future__ import annotations

import sys
import threading
import time

from pipeline_helpers import REPO

sys.path.insert(0, str(REPO / "workflow" / "rules"))
import scheduler_patch  # noqa: E402


def _fake_scheduler_class():
    class Scheduler:
        def __init__(self):
            self._open_jobs = threading.Semaphore(0)
            self.timers = 0

        def _schedule_reevalutation(self, delay):  # Snakemake's: one more timer per call
            self.timers += 1
            threading.Timer(delay, self._open_jobs.release).start()

    return Scheduler


def _wakeups(s, wait=0.15):
    time.sleep(wait)
    n = 0
    while s._open_jobs.acquire(blocking=False):
        n += 1
    return n


def test_unpatched_scheduler_wakes_once_per_call():
    s = _fake_scheduler_class()()
    for _ in range(5):
        s._schedule_reevalutation(0.01)
    assert _wakeups(s) == 5


def test_patched_scheduler_keeps_one_pending_timer_and_still_wakes():
    cls = _fake_scheduler_class()
    assert scheduler_patch.apply(cls)
    assert scheduler_patch.apply(cls)  # a second apply (the Snakefile is parsed again) is a no-op
    a, b = cls(), cls()
    for _ in range(5):
        a._schedule_reevalutation(0.01)
    b._schedule_reevalutation(0.01)  # a timer of its own: the flag is per scheduler
    assert (_wakeups(a), _wakeups(b, wait=0)) == (1, 1)
    a._schedule_reevalutation(0.01)  # the timer has fired: the next call schedules again
    assert _wakeups(a) == 1
    assert a.timers == 0  # the original method is not called


def test_class_without_the_method_is_left_alone():
    class Other:
        pass

    assert not scheduler_patch.apply(Other)
    assert not hasattr(Other, "_schedule_reevalutation")


def test_pinned_snakemake_has_the_method_the_patch_replaces():
    from snakemake.scheduling.job_scheduler import JobScheduler

    assert callable(getattr(JobScheduler, "_schedule_reevalutation", None))
