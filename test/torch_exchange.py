"""What the PyTorch cross-checks share: their command line, a seeded single-thread torch, and the exchange
with their C++ side (bin/<name>_torch_step), which reads named float32 matrices from one binary file
and writes its results to another:
    u32 count, then per array: u32 name length, name bytes, u32 rows, u32 cols, rows*cols float32."""
import pathlib
import struct
import subprocess

import numpy as np
import torch

from check_lib import parse_arguments


def write_arrays(path, arrays):
    with open(path, "wb") as f:
        f.write(struct.pack("<I", len(arrays)))
        for name, value in arrays.items():
            value = np.atleast_2d(np.asarray(value.numpy() if torch.is_tensor(value) else value, dtype=np.float32))
            encoded = name.encode()
            f.write(struct.pack("<I", len(encoded)) + encoded + struct.pack("<II", *value.shape))
            f.write(np.ascontiguousarray(value).tobytes())


def read_arrays(path):
    data = pathlib.Path(path).read_bytes()
    (count,), offset = struct.unpack_from("<I", data), 4
    arrays = {}
    for _ in range(count):
        (length,) = struct.unpack_from("<I", data, offset)
        offset += 4
        name = data[offset:offset + length].decode()
        offset += length
        rows, cols = struct.unpack_from("<II", data, offset)
        offset += 8
        arrays[name] = np.frombuffer(data, np.float32, rows * cols, offset).reshape(rows, cols)
        offset += 4 * rows * cols
    return arrays


def setup():
    """Parses --bin (the folder with the C++ side) and --work (for the exchanged files), seeds torch and pins it to
    one thread."""
    args = parse_arguments()
    torch.manual_seed(0)
    torch.set_num_threads(1)
    return pathlib.Path(args.bin), pathlib.Path(args.work)


def paired_arrays(expected, ours, program, check):
    """(name, the C++ side's array, torch's) for every expected array, as float32 matrices of the expected shape; an
    array `program` did not write is a failed verdict of the Checklist `check`."""
    for name, value in expected.items():
        value = np.atleast_2d(np.asarray(value, dtype=np.float32))
        if name not in ours:
            check.fail(f"{name}: not written by {program}")
            continue
        yield name, ours[name].reshape(value.shape), value


def run_cpp_side(bin_dir, program, work, inputs):
    """Writes `inputs`, runs bin_dir/program on them and returns the arrays it wrote."""
    write_arrays(work / "inputs.bin", inputs)
    subprocess.run([str(bin_dir / program), str(work / "inputs.bin"), str(work / "outputs.bin")], check=True)
    return read_arrays(work / "outputs.bin")
