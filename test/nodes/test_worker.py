"""The planner's background worker: jobs in order, a shutdown that never waits."""
import subprocess
import sys
import textwrap
import threading

from impulse_ros.nodes.worker import Worker
import pytest


def test_jobs_run_in_order_and_their_futures_carry_results_and_errors():
    worker = Worker('test_worker')
    order = []
    futures = [worker.submit(order.append, k) for k in range(5)]
    failing = worker.submit(lambda: 1 / 0)
    assert [f.result(5.0) for f in futures] == [None] * 5 and order == [0, 1, 2, 3, 4]
    with pytest.raises(ZeroDivisionError):
        failing.result(5.0)
    worker.shutdown()


def test_shutdown_cancels_what_has_not_started_and_returns_at_once():
    worker = Worker('test_worker')
    started, release = threading.Event(), threading.Event()
    running = worker.submit(lambda: (started.set(), release.wait())[1])
    queued = worker.submit(lambda: 'never')
    assert started.wait(5.0)
    worker.shutdown()                   # with the first job still under way
    assert queued.cancelled() and not running.done()
    with pytest.raises(RuntimeError, match='shut down'):
        worker.submit(lambda: None)
    release.set()
    assert running.result(5.0) is True


def test_a_process_exits_while_a_job_is_still_under_way():
    """A ThreadPoolExecutor's job would hold the interpreter's exit until it ended: never."""
    code = textwrap.dedent("""
        import threading
        from impulse_ros.nodes.worker import Worker
        worker = Worker('test_worker')
        started = threading.Event()
        worker.submit(lambda: (started.set(), threading.Event().wait()))
        assert started.wait(5.0)
        worker.shutdown()
        print('exiting')
    """)
    done = subprocess.run([sys.executable, '-c', code], capture_output=True, text=True,
                          timeout=60)
    assert done.returncode == 0 and done.stdout.strip() == 'exiting', done.stderr
