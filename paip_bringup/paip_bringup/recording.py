"""Episodes as rosbag2 files, written and read with the ``rosbags`` package.

rosbag2 itself is not on PyPI; ``rosbags`` writes and reads real rosbag2 bags (sqlite3 or mcap)
that ``ros2 bag play`` accepts. Messages are stored exactly as DDS delivered them (CDR bytes from
a raw subscription), so recording costs no deserialisation on the hot path; the project's own
interfaces are registered in the bag's type store from the installed ``.msg`` files.
"""
from __future__ import annotations

import pathlib
from collections.abc import Iterator
from typing import Any

from ament_index_python.packages import get_package_share_directory
from rclpy.serialization import deserialize_message
from rosbags.rosbag2 import Reader, StoragePlugin, Writer
from rosbags.typesys import Stores, get_types_from_msg, get_typestore

from paip_bringup.message_text import message_class

STORAGE = {'sqlite3': StoragePlugin.SQLITE3, 'mcap': StoragePlugin.MCAP}


def project_typestore():
    """The Jazzy type store plus every paip_msgs message (the bag needs their definitions)."""
    typestore = get_typestore(Stores.ROS2_JAZZY)
    msg_dir = pathlib.Path(get_package_share_directory('paip_msgs')) / 'msg'
    types: dict = {}
    for path in sorted(msg_dir.glob('*.msg')):
        types.update(get_types_from_msg(path.read_text(), f'paip_msgs/msg/{path.stem}'))
    typestore.register(types)
    return typestore


class BagRecorder:
    """Writes raw (CDR) messages of chosen topics into a new rosbag2 bag."""

    def __init__(self, path: str | pathlib.Path, topics: dict[str, str], storage: str = 'mcap'):
        """Open ``path`` (must not exist) for ``topics``: topic name to type name."""
        if storage not in STORAGE:
            raise ValueError(f"storage must be one of {sorted(STORAGE)}, not '{storage}'")
        self._writer = Writer(pathlib.Path(path), version=9, storage_plugin=STORAGE[storage])
        self._writer.open()
        typestore = project_typestore()
        self._connections = {
            topic: self._writer.add_connection(topic, type_name, typestore=typestore)
            for topic, type_name in topics.items()}
        self.count = 0

    def write(self, topic: str, stamp_ns: int, cdr: bytes) -> None:
        """Store one serialised message received at ``stamp_ns`` (sim time)."""
        self._writer.write(self._connections[topic], stamp_ns, cdr)
        self.count += 1

    def close(self) -> None:
        """Finish the bag (writes its metadata)."""
        self._writer.close()


def read_bag(path: str | pathlib.Path,
             topics: set[str] | None = None) -> Iterator[tuple[str, int, Any]]:
    """Yield (topic, stamp_ns, message) from a bag, in time order, as rclpy messages."""
    with Reader(pathlib.Path(path)) as reader:
        connections = [c for c in reader.connections if topics is None or c.topic in topics]
        classes = {c.id: message_class(c.msgtype) for c in connections}
        for connection, stamp, raw in reader.messages(connections=connections):
            yield connection.topic, stamp, deserialize_message(raw, classes[connection.id])
