"""One hostile case in a child interpreter of its own process group, under a time limit: a
case that hangs (or leaves a forked grandchild hanging) is killed with its whole group and
reported as a hang, a case that crashes is reported with its signal, never the test run.
:func:`run_argv` does the same for any command (the tests of the programs and snippets)."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import textwrap
from dataclasses import dataclass
from typing import Any


@dataclass
class Outcome:
    """What the child did: its exit code (negative: killed by that signal), its output, and
    whether the time limit ended it."""

    code: int
    out: str
    err: str
    hung: bool

    def explain(self) -> str:
        what = "hung (killed at the time limit)" if self.hung else f"exited {self.code}"
        return f"the child {what}\n--- stdout\n{self.out[-3000:]}\n--- stderr\n{self.err[-3000:]}"


def run(code: str, *args: str, timeout: float = 60.0, env: dict[str, str] | None = None) -> Outcome:
    """Runs ``code`` (dedented) as ``python -c`` with ``args``, with ``env`` added to this
    process's environment; see :func:`run_argv`."""
    argv = [sys.executable, "-c", textwrap.dedent(code), *args]
    return run_argv(argv, timeout=timeout, env={**os.environ, **(env or {})})


def run_argv(
    argv: list[str],
    *,
    timeout: float,
    cwd: str | os.PathLike[str] | None = None,
    env: dict[str, str] | None = None,
) -> Outcome:
    """Runs ``argv`` in a process group of its own (stdin closed), in ``cwd`` with exactly
    ``env`` (this process's environment when None). Once it ends, or on the time limit, the
    whole group is killed (SIGKILL: a hang may ignore SIGINT), so nothing it forked outlives it."""
    p = subprocess.Popen(
        argv,
        cwd=cwd,
        stdin=subprocess.DEVNULL,
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
        env=env,
    )
    try:
        out, err = p.communicate(timeout=timeout)
        hung = False
    except subprocess.TimeoutExpired:
        hung = True
    finally:
        # Whatever happened, nothing of the case outlives it (forked grandchildren included).
        try:
            os.killpg(p.pid, signal.SIGKILL)
        except ProcessLookupError:
            pass
    if hung:
        out, err = p.communicate()
    return Outcome(p.returncode, out, err, hung)


def ok(code: str, *args: str, timeout: float = 60.0) -> str:
    """Runs the case and asserts it exited 0 within the limit; its stdout."""
    o = run(code, *args, timeout=timeout)
    assert not o.hung and o.code == 0, o.explain()
    return o.out


def ok_json(code: str, *args: str, timeout: float = 60.0) -> dict[str, Any]:
    """Runs the case as :func:`ok` does; the last line of its stdout, read as JSON."""
    result: dict[str, Any] = json.loads(ok(code, *args, timeout=timeout).strip().splitlines()[-1])
    return result
