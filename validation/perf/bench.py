"""What every benchmark here prints beside its figures: the machine load (``uptime``) and timed calls."""

import os
import subprocess
import time


def uptime() -> str:
    """The ``uptime`` line (load averages), or the load averages alone where ``uptime`` is missing."""
    try:
        return subprocess.run(["uptime"], capture_output=True, text=True, check=False).stdout.strip()
    except OSError:
        return "load average: %.2f, %.2f, %.2f" % os.getloadavg()


def timed(f):
    """(result of ``f()``, wall [s], CPU of this process [s])."""
    t, c = time.perf_counter(), time.process_time()
    r = f()
    return r, time.perf_counter() - t, time.process_time() - c
