"""Whole-process timings count the CPU of every process a command starts."""

from __future__ import annotations

import sys

import pytest

from emseat_sym.bench import process_bench

_BURN = ("import time\nt = time.process_time()\n"
         "while time.process_time() - t < 0.3:\n    pass\n")
_LEAVE_BEHIND = ("import subprocess, sys\n"
                 f"subprocess.Popen([sys.executable, '-c', {_BURN!r}])\n")


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="a Linux subreaper")
def test_a_process_the_command_leaves_behind_is_waited_for_and_counted():
    # the command exits at once; the process it started works 0.3 s of CPU on its own
    before = process_bench._children()      # e.g. a drawing server of an earlier test
    r = process_bench.time_command(["-c", _LEAVE_BEHIND], env={})
    assert r["cpu_s"] >= 0.3
    assert not process_bench._children() - before   # nothing of it left to take a core
