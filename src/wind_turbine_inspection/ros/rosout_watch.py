"""RosoutWatch: the /rosout lines of one node, for rostests that check a node says why it refused
something (the bad-input tests of the SLAM and synthetic depth nodes)."""

import threading
import time
from typing import List

import rosgraph_msgs.msg
import rospy


class RosoutWatch:
    def __init__(self, node_name_suffix: str):
        self._suffix = node_name_suffix
        self._lock = threading.Lock()
        self._lines: List[str] = []
        rospy.Subscriber("/rosout", rosgraph_msgs.msg.Log, self._on_log, queue_size=500)

    def _on_log(self, msg) -> None:
        if msg.name.rstrip("/").endswith(self._suffix):
            with self._lock:
                self._lines.append(msg.msg)

    def lines(self) -> List[str]:
        with self._lock:
            return list(self._lines)

    def said(self, text: str, timeout: float = 8.0) -> bool:
        """Whether a line containing `text` arrives within `timeout` seconds (or came already)."""
        deadline = time.monotonic() + timeout
        while time.monotonic() < deadline:
            if any(text in line for line in self.lines()):
                return True
            time.sleep(0.1)
        return any(text in line for line in self.lines())
