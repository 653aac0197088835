"""Shared by the module's tests: a script run in a child Python and stopped by SIGINT."""
import os
import signal
import subprocess
import sys
import time

import pytest


@pytest.fixture
def interrupt_after():
    """run(script, delay=0.5, timeout=60): starts `script` in a child Python, waits for its
    first line ("started"), sends SIGINT `delay` seconds later; returns (exit code, the rest of
    its output, seconds from the signal to its end)."""
    def run(script, delay=0.5, timeout=60):
        p = subprocess.Popen([sys.executable, "-c", script], stdout=subprocess.PIPE, text=True,
                             env=os.environ)
        assert p.stdout.readline().strip() == "started"
        time.sleep(delay)
        sent = time.monotonic()
        p.send_signal(signal.SIGINT)
        out, _ = p.communicate(timeout=timeout)
        return p.returncode, out, time.monotonic() - sent
    return run
