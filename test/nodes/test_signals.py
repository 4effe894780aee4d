"""Stop signals recorded, never raised (:mod:`impulse_ros.nodes.signals`)."""
import signal

from impulse_ros.nodes.signals import STOP_SIGNALS, StopSignals


def test_a_sigint_pending_at_install_is_a_stop_and_the_handlers_are_installed(monkeypatch):
    originals = {s: signal.getsignal(s) for s in STOP_SIGNALS}
    real, raised = signal.signal, []

    def pending_sigint(signum, handler):
        # What CPython does when a SIGINT is pending under its default handler: signal.signal
        # runs that handler, which raises, before it changes anything.
        if not raised:
            raised.append(signum)
            raise KeyboardInterrupt
        return real(signum, handler)
    monkeypatch.setattr(signal, 'signal', pending_sigint)
    try:
        stop = StopSignals().install()
        assert raised and stop.received == [signal.SIGINT]
        assert all(signal.getsignal(s) is stop for s in STOP_SIGNALS)
        stop(signal.SIGTERM, None)                 # and what comes later is recorded too
        assert stop.received == [signal.SIGINT, signal.SIGTERM]
    finally:
        for s, handler in originals.items():
            real(s, handler)
