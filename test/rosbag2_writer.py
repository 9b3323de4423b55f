"""ROS 2 bags written without ROS 2, for the tests and the fuzz corpus: CDR payloads as rclcpp serialises them
(XCDR1 little endian: a 4-byte encapsulation header, then each field aligned to its size, counted from the end of
the header) and rosbag2's sqlite3 storage (its tables topics and messages)."""
import sqlite3
import struct


class Cdr:
    def __init__(self):
        self.body = bytearray()

    def put(self, fmt, *values):
        size = struct.calcsize("<" + fmt[-1])
        self.body += b"\0" * (-len(self.body) % size)
        self.body += struct.pack("<" + fmt, *values)

    def string(self, text):
        data = text.encode() + b"\0"
        self.put("I", len(data))
        self.body += data

    def header(self, sec, nanosec, frame_id=""):
        self.put("i", sec)
        self.put("I", nanosec)
        self.string(frame_id)

    def doubles(self, values):
        self.put("I", len(values))
        if values:
            self.put(f"{len(values)}d", *values)

    def bytes(self):
        return b"\0\x01\0\0" + bytes(self.body)


def cdr_joint_state(sec, nanosec, names, position, velocity, effort, frame_id=""):
    """sensor_msgs/msg/JointState"""
    out = Cdr()
    out.header(sec, nanosec, frame_id)
    out.put("I", len(names))
    for name in names:
        out.string(name)
    for values in (position, velocity, effort):
        out.doubles(list(values))
    return out.bytes()


def cdr_step_outcome(sec, nanosec, reward, terminated, truncated, frame_id=""):
    """corimp/msg/StepOutcome (msg/StepOutcome.msg)"""
    out = Cdr()
    out.header(sec, nanosec, frame_id)
    out.put("d", reward)
    out.put("B", bool(terminated))
    out.put("B", bool(truncated))
    return out.bytes()


def write_db3(path, messages):
    """`messages`, (topic, ROS 2 type, record time ns, CDR payload) in record order, as a rosbag2 sqlite3 file"""
    db = sqlite3.connect(path)
    db.execute("CREATE TABLE topics(id INTEGER PRIMARY KEY, name TEXT NOT NULL, type TEXT NOT NULL, "
               "serialization_format TEXT NOT NULL, offered_qos_profiles TEXT NOT NULL)")
    db.execute("CREATE TABLE messages(id INTEGER PRIMARY KEY, topic_id INTEGER NOT NULL, timestamp INTEGER NOT NULL, "
               "data BLOB NOT NULL)")
    db.execute("CREATE INDEX timestamp_idx ON messages (timestamp ASC)")
    topics = sorted({(topic, msgtype) for topic, msgtype, _, _ in messages})
    ids = {topic: i + 1 for i, (topic, _) in enumerate(topics)}
    db.executemany("INSERT INTO topics VALUES (?, ?, ?, 'cdr', '')", [(ids[t], t, m) for t, m in topics])
    db.executemany("INSERT INTO messages (topic_id, timestamp, data) VALUES (?, ?, ?)",
                   [(ids[t], ns, data) for t, _, ns, data in messages])
    db.commit()
    db.close()
