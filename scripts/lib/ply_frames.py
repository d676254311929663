"""Read pcsph's binary PLY frames (float properties, uint id) without third-party modules."""
import struct


def read_frame(path):
    """(time, {property: list}) of one frame written by `pcsph run`."""
    with open(path, "rb") as f:
        data = f.read()
    end = data.index(b"end_header\n") + len(b"end_header\n")
    header = data[:end].decode()
    n = int(header.split("element vertex ")[1].split()[0])
    props = [l.split()[1:] for l in header.splitlines() if l.startswith("property")]
    fmt = "<" + "".join("f" if kind == "float" else "I" for kind, _ in props)
    size = struct.calcsize(fmt)
    cols = {name: [] for _, name in props}
    for k in range(n):
        row = struct.unpack_from(fmt, data, end + k * size)
        for (_, name), v in zip(props, row):
            cols[name].append(v)
    time = float(header.split("time ")[1].split()[0])
    return time, cols


def start_positions(path):
    """{id: (x, y)} of the particles of the frame at `path` (the frames need the `id` field)."""
    _, first = read_frame(path)
    return {i: (x, y) for i, x, y in zip(first["id"], first["x"], first["y"])}
