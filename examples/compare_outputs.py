"""Compares `name decimal bits` lines of a target (firmware, WASM) with the host's.

Every value must be the host's bit for bit, analytic ones (the core's own libm, AGM
and quadrature, the same code on every target) and Monte Carlo ones and counts alike.
Lines starting with '#' are ignored.
Usage: python3 compare_outputs.py HOST TARGET LABEL
"""
import struct
import sys


def read(path):
    rows = {}
    for line in open(path):
        line = line.strip()
        if not line or line.startswith("#"):
            continue
        parts = line.split()
        rows[parts[0]] = parts[1:]
    return rows


def value(fields):
    if len(fields) == 2:
        return struct.unpack(">d", bytes.fromhex(fields[1]))[0]
    return int(fields[0])


host, target, label = read(sys.argv[1]), read(sys.argv[2]), sys.argv[3]
failures, exact = [], 0
for name, fields in host.items():
    if name not in target:
        failures.append(f"{name}: missing on {label}")
        continue
    if fields[-1] != target[name][-1]:
        h, t = value(fields), value(target[name])
        failures.append(f"{name}: host {h!r} vs {label} {t!r} (must be identical)")
if failures:
    print(f"{label}: MISMATCH\n  " + "\n  ".join(failures))
    sys.exit(1)
print(f"{label}: all {len(host)} values are the host's bit for bit")
