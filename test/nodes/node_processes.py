"""Nodes and ROS command lines run as subprocesses of a test, and nothing left behind.

Each process gets a session (and so a process group) of its own: SIGINT to the group
reaches it and its children as Ctrl-C in a terminal would, and the group can be killed
whole. Its output (stdout and stderr together) is read as it comes, so a test waits for
a line instead of sleeping. ``NodeProcesses.close`` kills whatever is still running,
including children that outlived their parent, and fails the test if there were any.
"""

from __future__ import annotations

import contextlib
import os
import signal
import subprocess
import sys
import threading
from pathlib import Path

import pytest

from ros_environment import TIMEOUT, environment, package_environment, wait_for

_GRACE = 5.0    # s the rest of a process group may take to exit after its leader


def group_members(group: int) -> list[str]:
    """Live processes (not zombies) of process group ``group``: "pid command" each."""
    members = []
    for stat in Path("/proc").glob("[0-9]*/stat"):
        try:
            text = stat.read_text()
        except OSError:          # exited meanwhile
            continue
        # pid (comm) state ppid pgrp ...; comm may hold spaces and parentheses
        state, _, pgrp = text[text.rindex(")") + 2:].split()[:3]
        if int(pgrp) == group and state != "Z":
            members.append(f"{stat.parent.name} {text[text.index('(') + 1:text.rindex(')')]}")
    return members


class NodeProcess:
    """One running command; ``output`` is what it printed so far."""

    def __init__(self, command: list[str], env: dict[str, str]):
        self.command = command
        self.popen = subprocess.Popen(command, env=env, stdout=subprocess.PIPE,
                                      stderr=subprocess.STDOUT, text=True,
                                      start_new_session=True)
        self._lines: list[str] = []
        self._reader = threading.Thread(target=self._read, daemon=True)
        self._reader.start()

    def _read(self) -> None:
        for line in self.popen.stdout:
            self._lines.append(line)

    @property
    def output(self) -> str:
        return "".join(self._lines)

    def wait_for_output(self, text: str, timeout: float = TIMEOUT) -> bool:
        """True once ``text`` was printed; False on a timeout or if it exited without."""
        wait_for(lambda: text in self.output or not self._reader.is_alive(), timeout)
        return text in self.output

    def finish(self, timeout: float = TIMEOUT) -> tuple[int, str]:
        """Wait for it to exit: (exit status, everything it printed). Fails the test if it
        is still running after ``timeout`` (killed by ``NodeProcesses.close``)."""
        try:
            code = self.popen.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            pytest.fail(f"{' '.join(self.command)} still running after {timeout:g} s:\n"
                        f"{self.output}")
        self._reader.join(timeout=TIMEOUT)
        return code, self.output

    def interrupt(self, group: bool = True, signum: int = signal.SIGINT,
                  timeout: float = TIMEOUT) -> tuple[int, str]:
        """SIGINT, or ``signum``, to its process group (as Ctrl-C) or to the process
        alone; then ``finish``."""
        if self.popen.poll() is None:
            if group:
                os.killpg(self.popen.pid, signum)
            else:
                self.popen.send_signal(signum)
        return self.finish(timeout)

    def kill(self) -> list[str]:
        """SIGKILL to its whole group; returns the members that were still alive.

        Once the process itself has exited, its helpers (multiprocessing's resource
        tracker, say) get a grace period to follow it before they count as left behind.
        """
        if self.popen.poll() is not None:
            wait_for(lambda: not group_members(self.popen.pid), _GRACE)
        alive = group_members(self.popen.pid)
        if alive:
            with contextlib.suppress(ProcessLookupError):   # gone meanwhile
                os.killpg(self.popen.pid, signal.SIGKILL)
        self.popen.wait(timeout=TIMEOUT)
        self._reader.join(timeout=TIMEOUT)
        return alive


class NodeProcesses:
    """The processes one test starts, in ``domain``; ``close`` at the test's end."""

    def __init__(self, domain: int):
        self.domain = domain
        self._started: list[NodeProcess] = []

    def start(self, *command: str) -> NodeProcess:
        """``command`` (e.g. ``ros2 launch ...``) in this test's domain."""
        return self._start(list(command), environment(self.domain))

    def module(self, name: str, *ros_arguments: str) -> NodeProcess:
        """``python -m traj5455_ros.nodes.<name> --ros-args ...``, as ``ros2 run`` would
        start it, from the traj5455_ros this test imports."""
        return self._start([sys.executable, "-m", f"traj5455_ros.nodes.{name}", "--ros-args",
                            *ros_arguments], package_environment(self.domain))

    def _start(self, command: list[str], env: dict[str, str]) -> NodeProcess:
        process = NodeProcess(command, env)
        self._started.append(process)
        return process

    def run(self, *command: str, timeout: float = 2 * TIMEOUT) -> tuple[int, str]:
        """Start ``command`` and wait for it to exit: (exit status, output)."""
        return self.start(*command).finish(timeout)

    def close(self) -> None:
        leftovers = [member for process in self._started for member in process.kill()]
        if leftovers:
            pytest.fail(f"processes left behind (killed): {', '.join(leftovers)}")
