#!/usr/bin/env python3
"""The mean of several checkpoints' online weights, as a new checkpoint directory (a copy of the
last one with its online.safetensors replaced): a first look at whether averaged weights play
better than the final ones (`docs/results/journal/strategy.md`). Standard library only.

    studies/average_checkpoints.py OUT_DIR CHECKPOINT_DIR...
    target/release/tennis-evaluator sweep --checkpoint OUT_DIR --skills 0.9
"""
import array
import json
import pathlib
import shutil
import struct
import sys


def read(path: pathlib.Path) -> tuple[bytes, array.array]:
    """A safetensors file of float32 tensors: its header bytes and its values."""
    data = path.read_bytes()
    length = struct.unpack("<Q", data[:8])[0]
    header = json.loads(data[8:8 + length])
    if any(t["dtype"] != "F32" for k, t in header.items() if k != "__metadata__"):
        sys.exit(f"error: {path} holds tensors other than float32")
    return data[:8 + length], array.array("f", data[8 + length:])


def main(out: str, checkpoints: list[str]) -> None:
    if not checkpoints:
        sys.exit("usage: average_checkpoints.py OUT_DIR CHECKPOINT_DIR...")
    header, total = read(pathlib.Path(checkpoints[0]) / "online.safetensors")
    sums = [float(v) for v in total]
    for checkpoint in checkpoints[1:]:
        other_header, values = read(pathlib.Path(checkpoint) / "online.safetensors")
        if other_header != header:
            sys.exit(f"error: {checkpoint} lays its tensors out differently")
        sums = [s + v for s, v in zip(sums, values)]
    mean = array.array("f", [s / len(checkpoints) for s in sums])
    target = pathlib.Path(out)
    if target.exists():
        shutil.rmtree(target)
    shutil.copytree(checkpoints[-1], target)
    (target / "online.safetensors").write_bytes(header + mean.tobytes())


if __name__ == "__main__":
    main(sys.argv[1], sys.argv[2:])
