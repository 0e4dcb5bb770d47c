#!/usr/bin/env python3
"""The simulator's rooms (docs/architecture.md, "The simulator's rooms"): every #include in src/sim/ resolves
to the room's own folder ("x.hpp", a private header) or to a public header <bioquad/sim/x.hpp> of the same
room or of a room before it in src/sim/CMakeLists.txt's order; the Python module includes public headers
only (and the Crazyflie driver's interface).
Exit 1 naming each include that breaks this."""
import pathlib
import re
import sys

root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).resolve().parents[2])
sim = root / "src/sim"
cmake = (sim / "CMakeLists.txt").read_text()
m = re.search(r"foreach\(room ([a-z_ ]+)\)", cmake)
if not m:
    sys.exit("test_rooms: no foreach(room ...) in src/sim/CMakeLists.txt")
# batch and crazyflie are built after bioquad_simcore, on every room of the list.
order = m.group(1).split() + ["batch", "crazyflie"]
rank = {room: i for i, room in enumerate(order)}

public = {}  # header name -> the room that owns it
for room in order:
    for h in (sim / room / "include/bioquad/sim").glob("*.hpp"):
        if h.name in public:
            sys.exit(f"test_rooms: {h.name} is public in {public[h.name]} and {room}")
        public[h.name] = room

errors = []
folders = {p.name for p in sim.iterdir() if p.is_dir()}
for extra in sorted(folders - set(order)):
    errors.append(f"src/sim/{extra}/: a folder that is no room of src/sim/CMakeLists.txt")
for f in sorted(sim.glob("*.[ch]pp")):
    errors.append(f"{f.relative_to(root)}: a source outside every room")

include = re.compile(r'^\s*#\s*include\s*([<"])([^>"]+)[>"]', re.M)
for room in order:
    for f in sorted((sim / room).rglob("*.[ch]pp")):
        for kind, name in include.findall(f.read_text()):
            where = f"{f.relative_to(root)}: #include {name}"
            if kind == '"':
                # the crazyflie room also includes the firmware's C headers and the out-of-tree controller
                # it drives (examples/crazyflie/), both on cmake/crazyflie.cmake's include path
                firmware = room == "crazyflie" and (name.endswith(".h") or (root / "examples/crazyflie" / name).is_file())
                if not (f.parent / name).is_file() and not firmware:
                    errors.append(f"{where}: not a header of this room's folder")
            elif name.startswith("bioquad/sim/"):
                owner = public.get(name.removeprefix("bioquad/sim/"))
                if owner is None:
                    errors.append(f"{where}: no room has this public header")
                elif rank[owner] > rank[room]:
                    errors.append(f"{where}: room {owner} comes after {room}")

for f in sorted((root / "python/src").glob("*.[ch]pp")):
    for kind, name in include.findall(f.read_text()):
        # its own headers, and the Crazyflie driver's interface (src/sim/crazyflie/, cmake/crazyflie.cmake)
        if kind == '"' and not (f.parent / name).is_file() and not (sim / "crazyflie" / name).is_file():
            errors.append(f"{f.relative_to(root)}: #include \"{name}\": not a public header")

if errors:
    print("test_rooms: " + str(len(errors)) + " includes break the rooms:\n  " + "\n  ".join(errors))
    sys.exit(1)
print(f"test_rooms: {len(order)} rooms, {len(public)} public headers, every include in order")
