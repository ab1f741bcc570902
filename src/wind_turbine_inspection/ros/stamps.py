"""Reading the header stamp of a serialized message without knowing its type."""

from __future__ import annotations

import struct
from typing import Optional


def header_stamp_of(buffer: bytes) -> Optional[float]:
    """The stamp (s) of a serialized message whose first field is a std_msgs/Header, else None.

    A Header serializes as uint32 seq, uint32 secs, uint32 nsecs, string frame_id, so the stamp is
    bytes 4..12 of every stamped message: rospy.AnyMsg subscribers can read it without the class.
    """
    if len(buffer) < 16:
        return None
    secs, nsecs = struct.unpack_from("<II", buffer, 4)
    if nsecs >= 1_000_000_000:
        return None
    return secs + nsecs * 1e-9
