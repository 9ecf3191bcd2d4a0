"""A dead-man guardian for outputs whose hardware holds its last value when the controller dies.

Sysfs PWM and a PCA9685 keep pulsing at the last duty cycle after the process that set it is
gone; a signal handler covers every catchable signal (:mod:`drivers.output.signals`), but not
SIGKILL, the OOM killer or a crash of the interpreter. For those, such a driver starts a small
guardian process that holds the read end of a pipe from the driver and knows how to put the
disarmed values on the hardware itself:

* the driver sends its *plan* (what to write to disarm, as JSON) at start and whenever its
  configuration changes;
* a clean ``close()`` sends ``release`` and closes the pipe: the guardian exits doing nothing;
* if the pipe closes without ``release`` — the controller died, however — the kernel closes
  its end, the guardian reads EOF at once, carries the plan out and exits.

Plan steps (each independent; a failing one does not stop the others):
``{"write": PATH, "text": TEXT}`` — write a sysfs attribute; ``{"i2c": BUS, "addr": ADDRESS,
"bytes": [REGISTER, DATA...]}`` — one I2C write through ``/dev/i2c-BUS``.

This file runs as a script under ``python -I`` (standard library only, so it starts fast and
cannot be broken by the environment); the guardian ignores the terminal's signals (it has its
own session) so a Ctrl-C cannot kill it before the controller has disarmed.
"""

from __future__ import annotations

import json
import os
import signal
import sys
from typing import Any

I2C_SLAVE = 0x0703
"""ioctl request that selects the 7-bit slave address of an i2c-dev file descriptor."""


def carry_out(plan: list[dict[str, Any]]) -> list[str]:
    """Perform the plan's steps; returns one text per failed step."""
    errors = []
    for step in plan:
        try:
            if "write" in step:
                fd = os.open(step["write"], os.O_WRONLY | os.O_TRUNC)
                try:
                    os.write(fd, str(step["text"]).encode())
                finally:
                    os.close(fd)
            elif "i2c" in step:
                import fcntl

                fd = os.open(f"/dev/i2c-{int(step['i2c'])}", os.O_RDWR)
                try:
                    fcntl.ioctl(fd, I2C_SLAVE, int(step["addr"]))
                    os.write(fd, bytes(step["bytes"]))
                finally:
                    os.close(fd)
            else:
                errors.append(f"unknown step {step!r}")
        except (OSError, KeyError, TypeError, ValueError) as exc:
            errors.append(f"{step}: {exc}")
    return errors


def guard(stream) -> int:
    """The guardian's loop on the pipe ``stream`` (text lines)."""
    plan: list[dict[str, Any]] = []
    for line in stream:
        try:
            msg = json.loads(line)
        except ValueError:
            continue
        if msg.get("release"):
            return 0
        if isinstance(msg.get("plan"), list):
            plan = msg["plan"]
    errors = carry_out(plan)
    name = os.environ.get("FCU_EMU_GUARDIAN_NAME", "output")
    try:
        print(f"fcu-emu guardian: the controller of {name} died; outputs put at their disarmed values"
              + (f" except: {'; '.join(errors)}" if errors else ""), file=sys.stderr, flush=True)
    except OSError:
        pass
    return 1 if errors else 0


class Guardian:
    """The driver's side: starts the guardian process and keeps its plan current.

    Args:
        name: for the guardian's message.
        plan: the first plan (see the module docstring).
    """

    def __init__(self, name: str, plan: list[dict[str, Any]]) -> None:
        import subprocess

        env = dict(os.environ, FCU_EMU_GUARDIAN_NAME=name)
        self._proc = subprocess.Popen(
            [sys.executable, "-I", "-S", os.path.abspath(__file__)], stdin=subprocess.PIPE, text=True,
            env=env, start_new_session=True, close_fds=True, stdout=subprocess.DEVNULL)
        self.pid = self._proc.pid
        self.update(plan)

    def update(self, plan: list[dict[str, Any]]) -> None:
        self._send({"plan": plan})

    def release(self) -> None:
        """The controller has disarmed cleanly: let the guardian go without acting."""
        self._send({"release": True})
        try:
            if self._proc.stdin is not None:
                self._proc.stdin.close()
        except OSError:
            pass
        try:
            self._proc.wait(timeout=2.0)
        except Exception:  # noqa: BLE001 - TimeoutExpired: it must not linger
            self._proc.kill()

    def _send(self, msg: dict[str, Any]) -> None:
        stdin = self._proc.stdin
        if stdin is None or stdin.closed:
            return
        try:
            stdin.write(json.dumps(msg) + "\n")
            stdin.flush()
        except (OSError, ValueError):
            pass


if __name__ == "__main__":
    for _sig in (signal.SIGINT, signal.SIGHUP, signal.SIGQUIT, signal.SIGTERM, signal.SIGTSTP):
        signal.signal(_sig, signal.SIG_IGN)
    sys.exit(guard(sys.stdin))
