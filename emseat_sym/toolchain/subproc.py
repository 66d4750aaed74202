"""Running the compiler with a time limit, and never leaving it behind.

Every call of the C compiler (the build and the ``--version`` probe) goes through
:func:`run_tool`: the tool runs in its own process group, so that on a timeout, an
interrupt (SIGINT, or SIGTERM turned into an exception by the command line) or any
other exception the whole group — a ``cc`` driver and the ``cc1``/``as``/``ld`` it
started, or a wrapper script and its children — is killed and reaped before the
exception travels on.

Compiles that run side by side in threads (:func:`~emseat_sym.toolchain.build.build_functions`)
are stopped together with :func:`stop_tools`: an interrupt reaches the main thread only,
which then kills the groups of the tools its workers are running.

The limits are :data:`DEFAULT_COMPILE_TIMEOUT` and :data:`DEFAULT_PROBE_TIMEOUT`; the
environment variable :data:`TIMEOUT_ENV_VAR` sets the compile limit (and caps the probe's).

Examples
--------
>>> run_tool(["/bin/sh", "-c", "echo hi"], timeout=5, what="a shell").stdout
'hi\\n'
>>> run_tool(["/bin/sh", "-c", "sleep 5"], timeout=0.2, what="a sleeping shell")
Traceback (most recent call last):
...
emseat_sym.errors.CompileError: a sleeping shell did not finish within 0.2 s and was stopped (raise the limit with EMSEAT_CC_TIMEOUT=SECONDS)
"""

from __future__ import annotations

import math
import os
import re
import signal
import subprocess
import threading
from collections.abc import Iterable, Sequence

from emseat_sym.errors import CompileError, ParameterError
from emseat_sym.paramspec import shown

__all__ = ["DEFAULT_COMPILE_TIMEOUT", "DEFAULT_PROBE_TIMEOUT", "MAX_COMPILE_TIMEOUT",
           "TIMEOUT_ENV_VAR", "RELAYED_LINES", "RELAYED_CHARS", "compile_timeout",
           "probe_timeout", "relayed", "run_tool", "stop_tools"]

DEFAULT_COMPILE_TIMEOUT = 120.0
"""Seconds one compile may take (the closed-loop objects take a few seconds each)."""

DEFAULT_PROBE_TIMEOUT = 10.0
"""Seconds ``cc --version`` may take."""

MAX_COMPILE_TIMEOUT = 86_400.0
"""Longest compile limit that may be set, s (a day)."""

TIMEOUT_ENV_VAR = "EMSEAT_CC_TIMEOUT"
"""Environment variable: the compile limit in seconds (the probe's is at most this)."""


RELAYED_LINES = 30
"""Most lines of a tool's output an error message relays (a failing compile's first
errors are the ones that explain it; a verbose driver prints thousands)."""

RELAYED_CHARS = 4000
"""Most characters of a tool's output an error message relays."""

_UNPRINTABLE = re.compile(r"[^\t\n\x20-\x7e\u00a0-\ud7ff\ue000-\ufffd]")


def relayed(text: str | bytes | None, lines: int = RELAYED_LINES,
            chars: int = RELAYED_CHARS) -> str:
    r"""A tool's output made fit for an error message: decoded (bytes as UTF-8, what is
    not UTF-8 replaced), control and binary characters shown as ``?``, and cut to its
    first ``lines`` lines and ``chars`` characters with a note saying so.

    Examples
    --------
    >>> print(relayed(b"a.c:1: error\x00\x1b\n" * 3, lines=2))
    a.c:1: error??
    a.c:1: error??
    ... (3 lines in all; the first 2 shown)
    """
    if isinstance(text, bytes):
        text = text.decode("utf-8", "replace")
    rows = _UNPRINTABLE.sub("?", (text or "").replace("\r\n", "\n")).rstrip().splitlines()
    out = "\n".join(rows[:lines])
    cut = len(out) > chars
    out = out[:chars]
    shown = out.count("\n") + 1 if out else 0
    if cut or shown < len(rows):
        out += (f"\n... ({len(rows)} line{'s' if len(rows) != 1 else ''} in all; "
                f"the first {shown} shown{', cut short' if cut else ''})")
    return out


def compile_timeout() -> float:
    """The compile limit: ``$EMSEAT_CC_TIMEOUT`` or :data:`DEFAULT_COMPILE_TIMEOUT`, s."""
    raw = os.environ.get(TIMEOUT_ENV_VAR, "").strip()
    if not raw:
        return DEFAULT_COMPILE_TIMEOUT
    try:
        value = float(raw)
    except ValueError:
        raise ParameterError(f"{TIMEOUT_ENV_VAR} = {shown(raw)} is not a number") from None
    # At most a day: a wait that long is a typo, and 1e308 s overflows the clock.
    if not (math.isfinite(value) and 0 < value <= MAX_COMPILE_TIMEOUT):
        raise ParameterError(f"{TIMEOUT_ENV_VAR} = {shown(raw)} is out of range; allowed "
                             f"(0, {MAX_COMPILE_TIMEOUT:g}] s")
    return value


def probe_timeout() -> float:
    """The ``--version`` limit: :data:`DEFAULT_PROBE_TIMEOUT`, at most the compile limit, s."""
    return min(DEFAULT_PROBE_TIMEOUT, compile_timeout())


def _kill_group(proc: subprocess.Popen) -> None:
    try:
        os.killpg(proc.pid, signal.SIGKILL)
    except (ProcessLookupError, PermissionError):
        pass
    proc.wait()


# The tool each thread is running now, by thread id (a thread runs one at a time).
_RUNNING: dict[int, subprocess.Popen] = {}


def stop_tools(thread_ids: Iterable[int]) -> int:
    """Kill the process group of the tool each of ``thread_ids`` is running, if any.

    The threads' own :func:`run_tool` calls then return (the tool died) and reap it.
    Returns how many groups were signalled.
    """
    stopped = 0
    for tid in thread_ids:
        proc = _RUNNING.get(tid)
        if proc is None or proc.returncode is not None:
            continue
        try:
            os.killpg(proc.pid, signal.SIGKILL)
            stopped += 1
        except (ProcessLookupError, PermissionError):
            pass
    return stopped


def run_tool(argv: Sequence[str], timeout: float, what: str,
             cwd=None) -> subprocess.CompletedProcess:
    """Run ``argv`` (text output captured, in folder ``cwd`` if given) and return it,
    whatever its exit status.

    Raises
    ------
    CompileError
        If it does not finish within ``timeout`` seconds (the message names ``what``),
        or cannot be started.
    """
    try:
        proc = subprocess.Popen(list(argv), stdin=subprocess.DEVNULL, stdout=subprocess.PIPE,
                                stderr=subprocess.PIPE, text=True, errors="replace",
                                start_new_session=True, cwd=cwd)
    except OSError as exc:
        raise CompileError(f"cannot run {what}: {exc}") from exc
    me = threading.get_ident()
    _RUNNING[me] = proc
    try:
        stdout, stderr = proc.communicate(timeout=timeout)
    except subprocess.TimeoutExpired:
        _kill_group(proc)
        raise CompileError(f"{what} did not finish within {timeout:g} s and was stopped "
                           f"(raise the limit with {TIMEOUT_ENV_VAR}=SECONDS)") from None
    except BaseException:
        _kill_group(proc)
        raise
    finally:
        _RUNNING.pop(me, None)
        for stream in (proc.stdout, proc.stderr):
            if stream is not None:
                stream.close()
    return subprocess.CompletedProcess(list(argv), proc.returncode, stdout, stderr)
