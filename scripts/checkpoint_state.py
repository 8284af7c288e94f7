#!/usr/bin/env python3
"""Prints the SHA-256 of the grain state held in a granseg checkpoint (checkpoint/state.bin).

The state is the clock (time, step, next id) and every per-grain array (positions,
velocities, forces, spins, torques, diameters, inverse masses and inertias, species,
ids), exactly as stored: two checkpoints with the same hash hold the same bits,
whatever else (observer sums, file sizes, format version) they record.

    python3 scripts/checkpoint_state.py RUN_DIR/checkpoint/state.bin [--grains]
"""
import hashlib
import struct
import sys


def state_bytes(data: bytes):
    if data[:8] != b"GRSGCKPT":
        raise SystemExit(f"{sys.argv[1]}: not a granseg checkpoint")
    dim = struct.unpack_from("<I", data, 12)[0]
    pos = 32  # magic, version, dimension, payload size, checksum
    (n_cfg,) = struct.unpack_from("<Q", data, pos)
    pos += 8 + n_cfg
    start = pos
    pos += 8 + 8 + 8  # time, step, next_id
    (grains,) = struct.unpack_from("<Q", data, pos)
    pos += 8
    vec = 8 * dim
    spin = 8 if dim == 2 else 24
    for size in (vec, vec, vec, spin, spin, 8, 8, 8, 1, 8):
        (count,) = struct.unpack_from("<Q", data, pos)
        if count != grains:
            raise SystemExit(f"{sys.argv[1]}: an array holds {count} entries for {grains} grains")
        pos += 8 + count * size
    return data[start:pos], grains


def main():
    if len(sys.argv) < 2:
        raise SystemExit(__doc__)
    with open(sys.argv[1], "rb") as f:
        state, grains = state_bytes(f.read())
    digest = hashlib.sha256(state).hexdigest()
    print(f"{digest} {grains}" if "--grains" in sys.argv else digest)


if __name__ == "__main__":
    main()
