"""A roslaunch of our launch files on a private ROS master, for headless runs (demo, run_mission).

The master listens on a free port on localhost only, so a run never meets another ROS graph on
the machine, and two runs can go side by side.
"""

from __future__ import annotations

import os
import signal
import socket
import subprocess
import threading
import time
import xmlrpc.client
from pathlib import Path
from typing import Dict, Iterable, Optional

import rosgraph


def free_port() -> int:
    with socket.socket(socket.AF_INET, socket.SOCK_STREAM) as sock:
        sock.bind(("127.0.0.1", 0))
        return sock.getsockname()[1]


class LaunchError(RuntimeError):
    pass


def _exit_on_signal(signum, _frame):
    # SIGTERM / SIGHUP end the run like Ctrl-C: the with-block's exit stops roslaunch and its master,
    # so a killed run_mission leaves no simulator flying on behind it
    raise SystemExit(128 + signum)


class LaunchSession:
    """`with LaunchSession(pkg, file, args, log) as s:` starts roslaunch (and its master), stops it after."""

    def __init__(self, package: str, launch_file: str, args: Optional[Dict[str, str]] = None,
                 log_path: Optional[os.PathLike] = None):
        self.package = package
        self.launch_file = launch_file
        self.args = dict(args or {})
        self.log_path = Path(log_path) if log_path else None
        self.port = free_port()
        self.master_uri = f"http://127.0.0.1:{self.port}"
        self.env = dict(os.environ, ROS_MASTER_URI=self.master_uri, ROS_IP="127.0.0.1")
        self.env.pop("ROS_HOSTNAME", None)
        self._process: Optional[subprocess.Popen] = None
        self._log = None

    def __enter__(self) -> LaunchSession:
        cmd = ["roslaunch", "-p", str(self.port), self.package, self.launch_file]
        cmd += [f"{key}:={value}" for key, value in self.args.items()]
        self._log = open(self.log_path, "wb") if self.log_path else subprocess.DEVNULL
        # A session of its own, so stopping it reaches every child and nothing is left behind.
        self._process = subprocess.Popen(cmd, env=self.env, stdout=self._log, stderr=subprocess.STDOUT,
                                         start_new_session=True)
        self._previous_handlers = {}
        if threading.current_thread() is threading.main_thread():
            for sig in (signal.SIGTERM, signal.SIGHUP):
                self._previous_handlers[sig] = signal.signal(sig, _exit_on_signal)
        return self

    def __exit__(self, *exc) -> None:
        try:
            self.stop()
        finally:
            for sig, handler in self._previous_handlers.items():
                signal.signal(sig, handler)

    @property
    def master(self) -> rosgraph.Master:
        return rosgraph.Master("/launch_session", master_uri=self.master_uri)

    def running(self) -> bool:
        return self._process is not None and self._process.poll() is None

    def wait_for_nodes(self, names: Iterable[str], timeout: float) -> None:
        """Block until every node name is registered with the master; LaunchError on timeout or exit."""
        wanted = set(names)
        deadline = time.monotonic() + timeout
        missing = wanted
        while time.monotonic() < deadline:
            if not self.running():
                raise LaunchError(f"roslaunch exited with status {self._process.returncode} "
                                  f"before {', '.join(sorted(missing))} came up (log: {self.log_path})")
            try:
                missing = wanted - set(self.node_names())
            except (OSError, xmlrpc.client.Fault):
                # the master is not up yet, or another XML-RPC server answers on its port (roslaunch's
                # own can be given the port free_port released before the master binds it); if the
                # master cannot start, roslaunch exits and that is reported above
                missing = wanted
            if not missing:
                return
            time.sleep(0.2)
        raise LaunchError(f"timed out after {timeout:g} s waiting for {', '.join(sorted(missing))} "
                          f"(log: {self.log_path})")

    def node_names(self) -> list:
        publishers, subscribers, services = self.master.getSystemState()
        names = set()
        for _, nodes in (*publishers, *subscribers, *services):
            names.update(nodes)
        return sorted(names)

    def stop(self, timeout: float = 20.0) -> Optional[int]:
        """SIGINT as Ctrl-C would (roslaunch then stops its nodes cleanly), escalate if it hangs."""
        if self._process is None:
            return None
        if self._process.poll() is None:
            for sig, wait in ((signal.SIGINT, timeout), (signal.SIGTERM, 5.0), (signal.SIGKILL, 5.0)):
                try:
                    os.killpg(self._process.pid, sig)
                except ProcessLookupError:
                    break
                try:
                    self._process.wait(wait)
                    break
                except subprocess.TimeoutExpired:
                    continue
        if self._log not in (None, subprocess.DEVNULL):
            self._log.close()
            self._log = None
        return self._process.returncode
