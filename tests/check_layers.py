#!/usr/bin/env python3
"""The layers of docs/architecture.md, held to by the #include lines of src/:
each folder includes only itself and the layers below it. A forbidden
include is printed as FILE:LINE and the check fails.

  core      the portable parallel layer: nothing of Winnow's above it
  dem       core
  coupling  core, dem
  cfd       core only: the fluid solver knows nothing of particles
  protocol  its C99 wire library and client (*.c, *.h): itself and the
            public header winnow/client.h only; the DEM server (*.cpp,
            *.hpp) may use everything below the drivers

Usage: check_layers.py SRC_DIR
"""
import pathlib
import re
import sys

ALLOWED = {
    "core": {"core"},
    "dem": {"core", "dem"},
    "coupling": {"core", "dem", "coupling"},
    "cfd": {"core", "cfd"},
}
C_LIBRARY = {"protocol", "winnow"}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/')


def allowed_for(path: pathlib.Path, layer: str):
    if layer in ALLOWED:
        return ALLOWED[layer]
    if layer == "protocol" and path.suffix in (".c", ".h"):
        return C_LIBRARY
    return None  # drivers, formats and the server: unrestricted here


def main(src: str) -> int:
    root = pathlib.Path(src)
    checked, bad = 0, []
    for path in sorted(root.rglob("*")):
        if path.suffix not in (".c", ".h", ".cpp", ".hpp"):
            continue
        layer = path.relative_to(root).parts[0]
        allowed = allowed_for(path, layer)
        if allowed is None:
            continue
        checked += 1
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if m and m.group(1) not in allowed:
                bad.append(f"{path}:{n}: {layer}/ includes {m.group(1)}/ ({line.strip()}); "
                           f"{layer}/ may include only " + ", ".join(a + "/" for a in sorted(allowed)))
    for b in bad:
        print(b)
    if checked < 50:
        print(f"check_layers: only {checked} files under {root}: is this the source folder?")
        return 1
    print(f"check_layers: {checked} files of the restricted layers, {len(bad)} forbidden includes")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "src"))
