#!/usr/bin/env python3
"""The layers of docs/architecture.md, held to by the #include lines of src/:
each folder includes only itself and the layers below it. A forbidden
include is printed as FILE:LINE and the check fails.

  core      the portable parallel layer: nothing of Winnow's above it
  dem       core
  coupling  core, dem
  cfd       core only: the fluid solver knows nothing of particles
  link      the C99 wire library and client: itself and the public
            header winnow/client.h only
  formats   core, dem, coupling, cfd
  server    those, formats and link
  drivers   those, formats and link (not server: `winnow run` starts the
            server as a process, it does not link it)

The build holds the same rules (cmake/WinnowLayers.cmake: each layer's
include root is visible only to the targets that link it); this check
also names file and line, and catches a relative "../" include.

Usage: check_layers.py SRC_DIR
"""
import pathlib
import re
import sys

BELOW_FORMATS = {"core", "dem", "coupling", "cfd"}
ALLOWED = {
    "core": {"core"},
    "dem": {"core", "dem"},
    "coupling": {"core", "dem", "coupling"},
    "cfd": {"core", "cfd"},
    "link": {"link", "winnow"},
    "formats": BELOW_FORMATS | {"formats"},
    "server": BELOW_FORMATS | {"formats", "link", "winnow", "server"},
    "drivers": BELOW_FORMATS | {"formats", "link", "winnow", "drivers"},
}
INCLUDE = re.compile(r'^\s*#\s*include\s+"([a-z_]+)/')
RELATIVE = re.compile(r'^\s*#\s*include\s+"\.\./')


def main(src: str) -> int:
    root = pathlib.Path(src)
    checked, bad = 0, []
    for path in sorted(root.rglob("*")):
        if path.suffix not in (".c", ".h", ".cpp", ".hpp"):
            continue
        layer = path.relative_to(root).parts[0]
        allowed = ALLOWED.get(layer)
        if allowed is None:
            bad.append(f"{path}: src/{layer}/ is not a layer of docs/architecture.md")
            continue
        checked += 1
        for n, line in enumerate(path.read_text().splitlines(), 1):
            m = INCLUDE.match(line)
            if RELATIVE.match(line):
                bad.append(f"{path}:{n}: a relative include ({line.strip()}); include \"<layer>/name\"")
            elif m and m.group(1) not in allowed:
                bad.append(f"{path}:{n}: {layer}/ includes {m.group(1)}/ ({line.strip()}); "
                           f"{layer}/ may include only " + ", ".join(a + "/" for a in sorted(allowed)))
    for b in bad:
        print(b)
    if checked < 50:
        print(f"check_layers: only {checked} files under {root}: is this the source folder?")
        return 1
    print(f"check_layers: {checked} files in {len(ALLOWED)} layers, {len(bad)} forbidden includes")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1] if len(sys.argv) > 1 else "src"))
