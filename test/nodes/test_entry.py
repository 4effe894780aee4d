"""
SIGTERM and SIGINT at any time end both executables quietly with exit code 0 (issue 15).

Real processes on real DDS (this test process's domain, see conftest).  A signal is
sent at a delay after the executable has imported its module (the node is then being
built: rclpy.init, the parameters, the tables) up to well into the spin, and twice in a
row (the second while the node is being destroyed).  The cases of one executable run
concurrently, so the whole file takes seconds, not minutes.  (The invalid configuration's
one line and exit 1: test_nodes.)
"""
import os
import signal
import subprocess
import sys
import threading
import time

import pytest

ROOT = os.path.join(os.path.dirname(__file__), '..', '..')
# What the console script does (impulse_ros.nodes.entry): the stop handlers first, then the
# imports and the node's run; here the module is imported before the run, which says so.
# (A stop before the handlers is Python's KeyboardInterrupt, in any program.)
WRAPPER = ('import importlib, sys\n'
           'from impulse_ros.nodes.signals import StopSignals\n'
           'stop = StopSignals().install()\n'
           'module = importlib.import_module(sys.argv[1])\n'
           'from impulse_ros.nodes.msgs import run\n'
           'print("imported", file=sys.stderr, flush=True)\n'
           'sys.exit(run(getattr(module, sys.argv[2]), None, stop))\n')
NODE_CLASS = {'planner_node': 'PlannerNode', 'sim_puck_node': 'SimPuckNode'}
BUILT = {'planner_node': 'planning for', 'sim_puck_node': 'simulating'}   #: its last line built
SPIN = 'spin'   #: a delay: 0.2 s after the node said it was built
TERM, INT = signal.SIGTERM, signal.SIGINT
CASES = {   #: (signals, delay [s] after the import, or SPIN)
    'planner_node': [((TERM,), 0.0), ((INT,), 0.05), ((TERM,), 0.2), ((INT,), 0.5),
                     ((INT,), SPIN), ((TERM,), SPIN), ((TERM, INT), SPIN)],
    'sim_puck_node': [((INT,), 0.0), ((TERM,), SPIN), ((INT, TERM), SPIN)],
}


def _default_sigint():
    """Give the child the default SIGINT (a background shell would leave it ignored)."""
    signal.signal(signal.SIGINT, signal.SIG_DFL)


class Case:
    """One executable, signalled ``signals`` at ``delay`` after it imported its module."""

    def __init__(self, executable, signals, delay):
        self.executable, self.signals, self.delay = executable, signals, delay
        self.lines, self.phase = [], None
        self.imported = threading.Event()
        self.proc = subprocess.Popen(
            [sys.executable, '-c', WRAPPER, f'impulse_ros.nodes.{executable}',
             NODE_CLASS[executable]], cwd=ROOT,
            stdout=subprocess.DEVNULL, stderr=subprocess.PIPE, text=True,
            preexec_fn=_default_sigint, env=dict(os.environ, PYTHONFAULTHANDLER='1'))
        threading.Thread(target=self._read, daemon=True).start()

    def _read(self):
        for line in self.proc.stderr:
            self.lines.append(line)
            if line.strip() == 'imported':
                self.imported.set()

    def _built(self):
        return any(BUILT[self.executable] in ln for ln in self.lines)

    def signal_and_wait(self):
        """Send the signals at the delay; return (exit code, stderr)."""
        assert self.imported.wait(60.0), f'{self.executable} never imported: {self.lines}'
        if self.delay == SPIN:
            end = time.monotonic() + 60.0
            while not self._built() and time.monotonic() < end:
                time.sleep(0.01)
            time.sleep(0.2)
        else:
            time.sleep(self.delay)
        built = self._built()
        self.phase = 'spin' if built else 'construction'
        for k, sig in enumerate(self.signals):
            if k:
                time.sleep(0.01)
            self.proc.send_signal(sig)
        try:
            code = self.proc.wait(timeout=30.0)
        except subprocess.TimeoutExpired:
            self.proc.send_signal(signal.SIGABRT)   # faulthandler: where it hangs
            time.sleep(1.0)
            self.proc.kill()
            self.proc.wait()
            return 'hung', ''.join(self.lines)
        time.sleep(0.05)        # the reader drains what is left
        return code, ''.join(self.lines)


def _run_cases(cases):
    results = [None] * len(cases)

    def one(i):
        results[i] = cases[i].signal_and_wait()
    threads = [threading.Thread(target=one, args=(i,)) for i in range(len(cases))]
    for t in threads:
        t.start()
    for t in threads:
        t.join(90.0)
    return results


@pytest.mark.parametrize('executable', sorted(CASES))
def test_a_stop_signal_at_any_time_exits_zero_without_a_traceback(executable):
    cases = [Case(executable, signals, delay) for signals, delay in CASES[executable]]
    for case, (code, err) in zip(cases, _run_cases(cases)):
        what = f'{executable} {[s.name for s in case.signals]} at {case.delay} s ({case.phase})'
        assert 'Traceback' not in err, f'{what}:\n{err}'
        assert code == 0, f'{what}: exit code {code}\n{err}'
        assert 'invalid configuration' not in err and 'Error' not in err, f'{what}:\n{err}'
    phases = {c.phase for c in cases}
    assert phases == {'construction', 'spin'}, phases   # both were exercised (a case at
    # delay 0 is always under construction: rclpy.init alone takes longer)


def _importing(pid, timeout=20.0):
    """Wait until process ``pid`` has mapped a compiled ROS or numpy library: it is importing."""
    end = time.monotonic() + timeout
    while time.monotonic() < end:
        with open(f'/proc/{pid}/maps', encoding='utf-8') as fh:
            if any(k in fh.read() for k in ('rclpy', 'rosidl', 'numpy', 'rcutils')):
                return True
        time.sleep(0.002)
    return False


@pytest.mark.parametrize('executable', ['planner_node', 'sim_puck_node'])
@pytest.mark.parametrize('sig', [INT, TERM])
def test_a_stop_while_the_console_script_imports_is_quiet(executable, sig):
    # The console script installs its stop handlers before it imports rclpy, the messages
    # and the mechanics (most of start-up), so a signal in the middle of them is a clean stop.
    exe = os.path.join(os.path.dirname(sys.executable), executable)
    proc = subprocess.Popen([exe], cwd=ROOT, stdout=subprocess.DEVNULL, stderr=subprocess.PIPE,
                            text=True, preexec_fn=_default_sigint)
    assert _importing(proc.pid)
    proc.send_signal(sig)
    _, err = proc.communicate(timeout=30)
    assert proc.returncode == 0 and 'Traceback' not in err, (proc.returncode, err)
    assert BUILT[executable] not in err      # it stopped before the node was built
