#!/usr/bin/env python3
"""ROS 2 bags read without ROS 2 (corimp/bag2), on the third-party fixtures of ../shared/data/ros2 read in place:
1. every message of every storage file (topic, log time, payload bytes, in time order) and the file's topics, span
   and count, as ros2_bag_dump gives them, equal what python's sqlite3 and a plain reading of the MCAP records
   here give (zstd chunks through the zstd command); the JointState, Float64, Float64MultiArray and Bool payloads
   decode to the values a CDR decoding here gives;
2. MCAP copies without their summary section (read by a linear scan) and re-chunked with lz4 and zstd give the same
   messages;
3. the rosbags-rs twins (sqlite3 and MCAP, the same messages) convert with test/data/converter_ros2_rosbags_rs.yaml
   to the same dataset bit for bit, and so do the lz4 copy and a split of the sqlite3 bag into two files;
4. truncated and corrupted copies give one line on stderr, a non-zero exit and no output file.
The copies are made in --work. Skipped (exit 77) if the fixtures are not there."""
import json
import os
import shutil
import sqlite3
import struct
import subprocess
import sys
import tempfile
import zlib

import h5py

from check_lib import argument_parser, check, parse_arguments, refusal, tool

HERE = os.path.dirname(os.path.abspath(__file__))
MAGIC = b"\x89MCAP0\r\n"
FOOTER_SIZE = 1 + 8 + 8 + 8 + 4
# storage file -> messages (the fixtures' README and metadata.yaml say so too)
COUNTS = {"rosbags-rs/test_bag_sqlite3/test_bag_sqlite3.db3": 188, "rosbags-rs/test_bag_mcap/test_bag_mcap.mcap": 188,
          "rosbag2/sqlite3/cdr_test/cdr_test_0.db3": 7, "rosbag2/mcap/cdr_test/cdr_test_0.mcap": 7,
          "rosbag2/mcap/convert_a/rewriter_a_0.mcap": 150, "rosbag2/mcap/wbag/wbag_0.mcap": 1246,
          "rosbag2/mcap/wbag/wbag_1.mcap": 1240, "rosbag2/mcap/wbag/wbag_2.mcap": 1240,
          "rosbag2/mcap/wbag/wbag_3.mcap": 1240, "rosbag2/mcap/wbag/wbag_4.mcap": 1108}
FOLDERS = ["rosbags-rs/test_bag_sqlite3", "rosbags-rs/test_bag_mcap", "rosbag2/sqlite3/cdr_test",
           "rosbag2/mcap/cdr_test", "rosbag2/mcap/convert_a", "rosbag2/mcap/wbag"]


# ---- a plain reading of MCAP records (foxglove/mcap website/docs/spec/index.md) ----
def u16(b, at):
    return struct.unpack_from("<H", b, at)[0]


def u32(b, at):
    return struct.unpack_from("<I", b, at)[0]


def u64(b, at):
    return struct.unpack_from("<Q", b, at)[0]


def string(b, at):
    n = u32(b, at)
    return b[at + 4:at + 4 + n].decode(), at + 4 + n


def tool_filter(command, data):
    return subprocess.run(command, input=data, capture_output=True, check=True).stdout


def decompress(compression, data):
    if compression == "":
        return data
    return tool_filter({"zstd": ["zstd", "-d", "-c"], "lz4": ["lz4", "-d", "-c"]}[compression], data)


def chunk_fields(content):
    """(start, end, uncompressed size, crc, compression, records) of a Chunk record's content"""
    start, end, size, crc = struct.unpack_from("<QQQI", content, 0)
    compression, at = string(content, 28)
    n = u64(content, at)
    return start, end, size, crc, compression, content[at + 8:at + 8 + n]


def top_records(data):
    """(opcode, content) of the records between the magics, to the footer"""
    check(data[:8] == MAGIC and data[-8:] == MAGIC, "MCAP magic")
    at = 8
    while at < len(data) - 8:
        op, n = data[at], u64(data, at + 1)
        yield op, data[at + 9:at + 9 + n]
        at += 9 + n


def first_chunk(data):
    """the file offset of the first Chunk record"""
    at = 8
    while data[at] != 0x06:
        at += 9 + u64(data, at + 1)
    return at


def mcap_messages(path):
    """every message of the data section, (topic, type, log_time, payload) in file order; and the topics"""
    with open(path, "rb") as f:
        data = f.read()
    schemas, channels, messages = {}, {}, []

    def walk(records, in_chunk):
        at = 0
        while at < len(records):
            op, n = records[at], u64(records, at + 1)
            content = records[at + 9:at + 9 + n]
            at += 9 + n
            if op == 0x03:
                name, _ = string(content, 2)
                schemas[u16(content, 0)] = name
            elif op == 0x04:
                topic, _ = string(content, 4)
                channels[u16(content, 0)] = (topic, schemas.get(u16(content, 2), ""))
            elif op == 0x05:
                topic, msgtype = channels[u16(content, 0)]
                messages.append((topic, msgtype, u64(content, 6), bytes(content[22:])))
            elif op == 0x06:
                _, _, size, _, compression, body = chunk_fields(content)
                records_ = decompress(compression, body)
                check(len(records_) == size, f"{path}: chunk size")
                walk(records_, True)
            elif op in (0x02, 0x0F) and not in_chunk:
                return True
        return False

    body = data[8:-8]
    walk(body, False)
    return messages, channels


def sqlite_messages(path):
    db = sqlite3.connect(f"file:{path}?immutable=1", uri=True)
    rows = db.execute("SELECT t.name, t.type, m.timestamp, m.data FROM messages m JOIN topics t ON m.topic_id = t.id "
                      "ORDER BY m.timestamp, m.id").fetchall()
    topics = {i: (n, t) for i, n, t in db.execute("SELECT id, name, type FROM topics")}
    db.close()
    return [(n, t, ts, bytes(d)) for n, t, ts, d in rows], topics


def python_messages(path):
    """the messages in time order (equal times in write order), as the readers must give them"""
    if path.endswith(".db3"):
        return sqlite_messages(path)
    messages, channels = mcap_messages(path)
    return sorted(messages, key=lambda m: m[2]), channels


# ---- CDR (XCDR1, little-endian: alignment counted after the 4-byte encapsulation header) ----
class Cdr:
    def __init__(self, data):
        check(data[:2] == b"\x00\x01", "CDR little-endian header")
        self.b, self.at = data, 4

    def take(self, fmt, size):
        self.at += (size - (self.at - 4) % size) % size
        value = struct.unpack_from("<" + fmt, self.b, self.at)[0]
        self.at += size
        return value

    def string(self):
        n = self.take("I", 4)
        text = self.b[self.at:self.at + n].rstrip(b"\x00").decode()
        self.at += n
        return text

    def doubles(self):
        return [self.take("d", 8) for _ in range(self.take("I", 4))]


def decode(msgtype, data):
    c = Cdr(data)
    if msgtype == "sensor_msgs/msg/JointState":
        value = {"sec": c.take("i", 4), "nanosec": c.take("I", 4), "frame_id": c.string()}
        value["name"] = [c.string() for _ in range(c.take("I", 4))]
        for field in ["position", "velocity", "effort"]:
            value[field] = c.doubles()
        return value
    if msgtype == "std_msgs/msg/Float64":
        return {"data": c.take("d", 8)}
    if msgtype == "std_msgs/msg/Bool":
        return {"data": c.take("B", 1) != 0}
    if msgtype == "std_msgs/msg/Float64MultiArray":
        dims = [{"label": c.string(), "size": c.take("I", 4), "stride": c.take("I", 4)} for _ in range(c.take("I", 4))]
        return {"dim": dims, "data_offset": c.take("I", 4), "data": c.doubles()}
    return None


def run(bin_dir, name, *args):
    return tool(bin_dir, name, *args, expect=None, timeout=300)


def dump(bin_dir, path):
    """ros2_bag_dump's files: [(header, [message lines])]"""
    result = run(bin_dir, "ros2_bag_dump", path)
    check(result.returncode == 0, f"ros2_bag_dump {path}: {result.stderr}")
    files = []
    for line in result.stdout.splitlines():
        record = json.loads(line)
        if "file" in record:
            files.append((record, []))
        else:
            files[-1][1].append(record)
    return files


def compare_file(bin_dir, path, expected_count=None, scanned=False, like=None):
    """ros2_bag_dump of one storage file against the python reading of `like` (default: the file itself)"""
    [(header, lines)] = dump(bin_dir, path)
    messages, _ = python_messages(like or path)
    check(len(lines) == len(messages), f"{path}: {len(lines)} messages, python reads {len(messages)}")
    if expected_count is not None:
        check(len(messages) == expected_count, f"{path}: python reads {len(messages)}, expected {expected_count}")
    check(header["selected"] == len(messages), f"{path}: select() counts {header['selected']}")
    check(header["scanned"] == scanned, f"{path}: scanned {header['scanned']}, expected {scanned}")
    check(header["begin"] == messages[0][2] and header["end"] == messages[-1][2], f"{path}: time span")
    decoded = 0
    for line, (topic, msgtype, time, data) in zip(lines, messages):
        check((line["topic"], line["time"], line["data"]) == (topic, time, data.hex()),
              f"{path}: message {topic} at {time} differs: {line['topic']} at {line['time']}")
        value = decode(msgtype, data)
        check(line["value"] == value, f"{path}: {topic} at {time} decodes to {line['value']}, python: {value}")
        decoded += value is not None
    return len(lines), decoded


# ---- copies of the fixtures, in --work ----
def footer(summary_start=0):
    return bytes([0x02]) + struct.pack("<QQQI", 20, summary_start, 0, 0) + MAGIC


def rewritten_mcap(source, target, compression=None):
    """`source` without its summary (a Footer saying none); with `compression` ("" for none), its chunks rewritten
    so compressed, with their CRC"""
    with open(source, "rb") as f:
        data = f.read()
    out = bytearray(MAGIC)
    for op, content in top_records(data):
        if op == 0x06 and compression is not None:
            start, end, size, crc, old, body = chunk_fields(content)
            records = decompress(old, body)
            packed = records if compression == "" else tool_filter(
                {"zstd": ["zstd", "-19", "-c"], "lz4": ["lz4", "-c"]}[compression], records)
            name = compression.encode()
            content = struct.pack("<QQQI", start, end, size, zlib.crc32(records)) + struct.pack("<I", len(name)) + name + \
                struct.pack("<Q", len(packed)) + packed
        if op == 0x02:
            break
        out += bytes([op]) + struct.pack("<Q", len(content)) + content
        if op == 0x0F:  # Data End: the summary followed
            break
    out += footer()
    with open(target, "wb") as f:
        f.write(out)


def split_sqlite(source_folder, target_folder):
    """the sqlite3 bag as a split bag of two files (the earlier half of the messages, the later), with metadata"""
    os.makedirs(target_folder)
    db3 = [f for f in os.listdir(source_folder) if f.endswith(".db3")][0]
    source = os.path.join(source_folder, db3)
    db = sqlite3.connect(f"file:{source}?immutable=1", uri=True)
    middle = db.execute("SELECT timestamp FROM messages ORDER BY timestamp LIMIT 1 OFFSET 94").fetchone()[0]
    db.close()
    names = []
    for part, condition in enumerate(["timestamp < ?", "timestamp >= ?"]):
        name = f"split_{part}.db3"
        target = os.path.join(target_folder, name)
        shutil.copy(source, target)
        os.chmod(target, 0o644)
        db = sqlite3.connect(target)
        db.execute(f"DELETE FROM messages WHERE NOT ({condition})", (middle,))
        db.commit()
        db.execute("VACUUM")
        db.close()
        names.append(name)
    with open(os.path.join(target_folder, "metadata.yaml"), "w") as f:
        f.write("rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
                "  compression_mode: ''\n  relative_file_paths:\n" + "".join(f"  - {n}\n" for n in names))


def rosbag2_metadata(folder, mode, files):
    with open(os.path.join(folder, "metadata.yaml"), "w") as f:
        f.write(f"rosbag2_bagfile_information:\n  version: 5\n  storage_identifier: sqlite3\n"
                f"  compression_format: zstd\n  compression_mode: {mode}\n  relative_file_paths:\n" +
                "".join(f"  - {n}\n" for n in files))


def file_compressed(source_folder, target_folder):
    """`ros2 bag record --compression-mode file`: each storage file zstd-compressed whole, <name>.db3.zstd"""
    os.makedirs(target_folder)
    db3 = [f for f in os.listdir(source_folder) if f.endswith(".db3")][0]
    subprocess.run(["zstd", "-q", os.path.join(source_folder, db3), "-o",
                    os.path.join(target_folder, db3 + ".zstd")], check=True)
    rosbag2_metadata(target_folder, "FILE", [db3 + ".zstd"])


def message_compressed(source_folder, target_folder):
    """`--compression-mode message`: each message's CDR payload a zstd frame (zstd's, with its content size)"""
    os.makedirs(target_folder)
    db3 = [f for f in os.listdir(source_folder) if f.endswith(".db3")][0]
    target = os.path.join(target_folder, db3)
    shutil.copy(os.path.join(source_folder, db3), target)
    os.chmod(target, 0o644)
    db = sqlite3.connect(target)
    rows = db.execute("SELECT id, data FROM messages").fetchall()
    payloads = os.path.join(target_folder, "payloads")
    os.makedirs(payloads)
    for row_id, data in rows:
        with open(os.path.join(payloads, str(row_id)), "wb") as f:
            f.write(data)
    subprocess.run(["zstd", "-q", "--rm", *[os.path.join(payloads, str(r)) for r, _ in rows]], check=True)
    for row_id, _ in rows:
        with open(os.path.join(payloads, f"{row_id}.zst"), "rb") as f:
            db.execute("UPDATE messages SET data = ? WHERE id = ?", (f.read(), row_id))
    db.commit()
    db.close()
    shutil.rmtree(payloads)
    rosbag2_metadata(target_folder, "MESSAGE", [db3])


def convert(bin_dir, bag, output):
    config = os.path.join(HERE, "data", "converter_ros2_rosbags_rs.yaml")
    result = run(bin_dir, "bag_to_hdf5", bag, "-o", output, "--config", config, "--quiet")
    check(result.returncode == 0, f"bag_to_hdf5 {bag}: {result.stderr}")
    return result.stdout


def dataset(path):
    with h5py.File(path, "r") as f:
        arrays = {}
        f.visititems(lambda name, item: arrays.update({name: item[()]}) if isinstance(item, h5py.Dataset) else None)
        attributes = {key: f["metadata"].attrs[key] for key in f["metadata"].attrs} if "metadata" in f else {}
    return arrays, attributes


def same_dataset(a, b, what):
    arrays_a, meta_a = dataset(a)
    arrays_b, meta_b = dataset(b)
    check(sorted(arrays_a) == sorted(arrays_b), f"{what}: datasets {sorted(arrays_a)} vs {sorted(arrays_b)}")
    for name in arrays_a:
        check(arrays_a[name].dtype == arrays_b[name].dtype and arrays_a[name].tobytes() == arrays_b[name].tobytes(),
              f"{what}: {name} differs")
    for key in set(meta_a) | set(meta_b):
        # the file names differ, and the window's record times: the MCAP twin was written 0.23 s later (its
        # messages keep their spacing); nothing else may
        if key not in ("bags", "time_window"):
            check(str(meta_a.get(key)) == str(meta_b.get(key)), f"{what}: metadata {key} differs")
    return len(arrays_a["observations"])


def refused(bin_dir, bag, work, expect):
    """bag_to_hdf5 on a damaged bag: one line naming the file and `expect`, non-zero exit, no output"""
    output = os.path.join(work, "refused.hdf5")
    config = os.path.join(HERE, "data", "converter_ros2_rosbags_rs.yaml")
    line = refusal(run(bin_dir, "bag_to_hdf5", bag, "-o", output, "--config", config, "--quiet"), expect, bag)
    check(os.path.basename(bag) in line, f"{bag}: the error does not name the file: {line}")
    left = [f for f in os.listdir(work) if f.startswith("refused")]
    check(not left, f"{bag}: left {left}")
    return line


def main():
    parser = argument_parser()
    parser.add_argument("--ros2", required=True)
    args = parse_arguments(parser)
    if not os.path.isdir(args.ros2):
        print(f"skipped: no ROS 2 fixtures at {args.ros2}")
        sys.exit(77)
    for command in ["zstd", "lz4"]:
        check(shutil.which(command), f"the {command} command is missing (scripts/apt-packages.txt)")
    fixture = lambda relative: os.path.join(args.ros2, relative)  # noqa: E731

    # 1. every fixture file, and each folder as a whole (metadata.yaml, the split bag's five files)
    for relative, count in COUNTS.items():
        messages, decoded = compare_file(args.bin, fixture(relative), count)
        print(f"{relative}: {messages} messages equal, {decoded} decoded")
    for folder in FOLDERS:
        files = dump(args.bin, fixture(folder))
        total = sum(len(lines) for _, lines in files)
        expected = sum(c for r, c in COUNTS.items() if r.startswith(folder + "/"))
        check(total == expected, f"{folder}: {total} messages, expected {expected}")
        print(f"{folder}/: {len(files)} storage files, {total} messages")

    # 2. no summary (linear scan), lz4 and zstd chunks
    mcaps = [r for r in COUNTS if r.endswith(".mcap")]
    for relative in mcaps:
        target = os.path.join(args.work, "nosummary_" + os.path.basename(relative))
        rewritten_mcap(fixture(relative), target)
        messages, _ = compare_file(args.bin, target, COUNTS[relative], scanned=True, like=fixture(relative))
        print(f"{relative} without summary: {messages} messages equal (linear scan)")
    twin = fixture("rosbags-rs/test_bag_mcap/test_bag_mcap.mcap")
    for compression in ["lz4", "zstd", ""]:
        target = os.path.join(args.work, f"{compression or 'crc'}.mcap")
        rewritten_mcap(twin, target, compression)
        messages, _ = compare_file(args.bin, target, 188, scanned=True, like=twin)
        print(f"test_bag_mcap re-chunked with {compression or 'no'} compression and a CRC: {messages} messages equal")

    # 3. the twins convert alike, and so do the lz4 copy and a split of the sqlite3 bag
    reference = os.path.join(args.work, "sqlite3.hdf5")
    print(convert(args.bin, fixture("rosbags-rs/test_bag_sqlite3"), reference).strip())
    split = os.path.join(args.work, "split_bag")
    split_sqlite(fixture("rosbags-rs/test_bag_sqlite3"), split)
    whole, each = os.path.join(args.work, "file_compressed"), os.path.join(args.work, "message_compressed")
    file_compressed(fixture("rosbags-rs/test_bag_sqlite3"), whole)
    message_compressed(fixture("rosbags-rs/test_bag_sqlite3"), each)
    for what, bag in [("mcap", fixture("rosbags-rs/test_bag_mcap")), ("lz4 mcap", os.path.join(args.work, "lz4.mcap")),
                      ("split sqlite3", split), ("the .db3 alone", fixture(COUNTS and list(COUNTS)[0])),
                      ("rosbag2 file compression", whole), ("rosbag2 message compression", each)]:
        output = os.path.join(args.work, what.replace(" ", "_").replace(".", "") + ".hdf5")
        convert(args.bin, bag, output)
        rows = same_dataset(reference, output, what)
        print(f"{what}: the same dataset as sqlite3 bit for bit ({rows} rows)")
    temporary = [f for f in os.listdir(tempfile.gettempdir()) if f.startswith("corimp-") and f.endswith(".db3")]
    check(not temporary, f"file compression left its decompressed copies: {temporary}")

    # 4. damaged copies
    with open(twin, "rb") as f:
        mcap = f.read()
    with open(fixture(list(COUNTS)[0]), "rb") as f:
        db3 = f.read()
    chunk = first_chunk(mcap)

    def flipped(name, at_fraction):  # a copy of a rewritten file with one byte in its chunk inverted
        with open(os.path.join(args.work, name), "rb") as f:
            data = f.read()
        chunk_at = first_chunk(data)
        at = chunk_at + 9 + int(u64(data, chunk_at + 1) * at_fraction)
        return data[:at] + bytes([data[at] ^ 0xFF]) + data[at + 1:]
    damaged = {"truncated.mcap": (mcap[:len(mcap) * 3 // 5], "truncated"),
               "no_chunk.mcap": (mcap[:chunk] + b"\x07" + mcap[chunk + 1:], "no Chunk record"),
               "bad_crc.mcap": (flipped("crc.mcap", 0.5), "fails its CRC"),
               "bad_lz4.mcap": (flipped("lz4.mcap", 0.5), "lz4"),
               "truncated.db3": (db3[:len(db3) // 2], "truncated"),
               "garbage.db3": (db3[:4096] + bytes(range(256)) * ((len(db3) - 4096) // 256), "corrupt"),
               "not_a_bag.mcap": (b"hello" * 10, "not an MCAP file"),
               "truncated.db3.zstd": (subprocess.run(["zstd", "-c", "-q", fixture(list(COUNTS)[0])], check=True,
                                                     capture_output=True).stdout[:2000], "truncated")}
    for name, (data, expect) in damaged.items():
        path = os.path.join(args.work, name)
        with open(path, "wb") as f:
            f.write(data)
        print(f"{name}: {refused(args.bin, path, args.work, expect)}")
    print("ROS 2 bags: ok")


if __name__ == "__main__":
    main()
