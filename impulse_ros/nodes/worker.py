"""
One background thread for the planner's long work, which a stop never waits for.

``concurrent.futures.ThreadPoolExecutor`` joins its threads when the interpreter exits, so a
SIGINT during a long plan (seconds for a many-sided polygon's first plan) ended the node only
once the plan was done.  A :class:`Worker` runs its jobs in order on one daemon thread:
:meth:`Worker.shutdown` cancels the jobs not started and returns at once, and a job under way
is abandoned with the process (its result has nobody left to use it).
"""
from __future__ import annotations

from concurrent.futures import Future
import queue
import threading

__all__ = ['Worker']


class Worker:
    """Run submitted callables one at a time, in order, on a daemon thread named ``name``."""

    def __init__(self, name):
        self._jobs = queue.SimpleQueue()
        self._lock = threading.Lock()
        self._closed = False
        self._thread = threading.Thread(target=self._run, name=name, daemon=True)
        self._thread.start()

    def submit(self, fn, *args, **kwargs) -> Future:
        """Queue ``fn(*args, **kwargs)``; return its future (RuntimeError after shutdown)."""
        future = Future()
        with self._lock:
            if self._closed:
                raise RuntimeError('cannot submit to a worker that was shut down')
            self._jobs.put((future, fn, args, kwargs))
        return future

    def shutdown(self):
        """Cancel the jobs not started, take no more, and return without waiting."""
        with self._lock:
            self._closed = True
        while True:
            try:
                job = self._jobs.get_nowait()
            except queue.Empty:
                break
            job[0].cancel()
        self._jobs.put(None)        # the thread ends after the job under way, if any

    def _run(self):
        while True:
            job = self._jobs.get()
            if job is None:
                return
            future, fn, args, kwargs = job
            if not future.set_running_or_notify_cancel():
                continue
            try:
                result = fn(*args, **kwargs)
            except BaseException as exc:  # noqa: B902 - the future carries it, as in concurrent
                future.set_exception(exc)
            else:
                future.set_result(result)
