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


def test_a_shorter_request_than_the_pending_timer_gets_its_own():
    cls = _fake_scheduler_class()
    scheduler_patch.apply(cls)
    s = cls()
    s._schedule_reevalutation(0.5)  # e.g. a queue-input wait
    s._schedule_reevalutation(0.01)  # a rate-limit re-check: earlier, so a timer of its own
    s._schedule_reevalutation(0.6)  # later than a pending one: none
    assert _wakeups(s) == 1
    assert _wakeups(s, wait=0.6) == 1  # the 0.5 s timer, and nothing after it


def test_the_pass_a_timer_wakes_can_schedule_the_next_timer():
    """The woken loop asks for the next timer at once: the fired one must no longer count as pending."""
    cls = _fake_scheduler_class()
    scheduler_patch.apply(cls)
    s = cls()
    woken = []

    class Loop:  # release() runs the next pass synchronously, before the timer thread returns
        def release(self):
            woken.append(time.monotonic())
            if len(woken) == 1:
                s._schedule_reevalutation(0.01)

    s._open_jobs = Loop()
    s._schedule_reevalutation(0.01)
    time.sleep(0.2)
    assert len(woken) == 2


def test_class_without_the_method_is_left_alone():
    class Other:
        pass

    assert not scheduler_patch.apply(Other)
    assert not hasattr(Other, "_schedule_reevalutation")


def test_pinned_snakemake_has_the_method_the_patch_replaces_and_the_semaphore_it_releases():
    import inspect

    from snakemake.scheduling.job_scheduler import JobScheduler

    assert callable(getattr(JobScheduler, "_schedule_reevalutation", None))
    # the patch's timer releases the loop's semaphore, as the method it replaces does
    assert "self._open_jobs = threading.Semaphore(" in inspect.getsource(JobScheduler.__init__)
    assert "self._open_jobs.release()" in inspect.getsource(JobScheduler._schedule_reevalutation)


def test_the_workflow_applies_the_patch():
    text = (REPO / "workflow" / "rules" / "common.smk").read_text()
    assert "import scheduler_patch\n" in text and "if not scheduler_patch.apply():" in text
