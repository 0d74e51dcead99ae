"""Reads the arrays of Winnow's VTK XML frames (appended raw binary, UInt64
headers, little endian: formats/vtk_writer) with numpy alone, so the
validation report needs no VTK installation."""
import re

import numpy as np

_TYPES = {"Float64": "<f8", "Float32": "<f4", "Int64": "<i8", "Int32": "<i4", "UInt8": "u1"}


def read_arrays(path, names):
    """{name: array} for the named DataArrays of one frame; a vector array
    has shape (n, components)."""
    with open(path, "rb") as f:
        data = f.read()
    start = data.index(b'<AppendedData encoding="raw">')
    base = data.index(b"_", start) + 1
    header = data[:start].decode("ascii", "replace")
    out = {}
    for m in re.finditer(r'<DataArray type="(\w+)" Name="(\w+)" NumberOfComponents="(\d+)" '
                         r'format="appended" offset="(\d+)"/>', header):
        kind, name, comps, offset = m.group(1), m.group(2), int(m.group(3)), int(m.group(4))
        if name not in names:
            continue
        at = base + offset
        nbytes = int(np.frombuffer(data, dtype="<u8", count=1, offset=at)[0])
        a = np.frombuffer(data, dtype=_TYPES[kind], count=nbytes // np.dtype(_TYPES[kind]).itemsize, offset=at + 8)
        out[name] = a.reshape(-1, comps) if comps > 1 else a
    missing = [n for n in names if n not in out]
    if missing:
        raise RuntimeError(f"{path}: no array {', '.join(missing)}")
    return out


def frame_times(pvd):
    """(time, file) of each frame listed in a .pvd collection, in order."""
    with open(pvd) as f:
        text = f.read()
    return [(float(t), name) for t, name in re.findall(r'timestep="([^"]+)"[^>]*file="([^"]+)"', text)]
