"""Compares `name decimal bits` lines of a target (firmware, WASM) with the host's.

Analytic values (names not starting with `mc_`) must agree to 1e-14 relative; Monte
Carlo values and counts must be identical. Lines starting with '#' are ignored.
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
    h, t = value(fields), value(target[name])
    if name.startswith("mc_"):
        if fields[-1] != target[name][-1]:
            failures.append(f"{name}: host {fields} vs {label} {target[name]} (must be identical)")
    elif abs(h - t) > 1e-14 * abs(h):
        failures.append(f"{name}: host {h!r} vs {label} {t!r} beyond 1e-14 relative")
    exact += fields[-1] == target[name][-1]
if failures:
    print(f"{label}: MISMATCH\n  " + "\n  ".join(failures))
    sys.exit(1)
print(f"{label}: all {len(host)} values agree with the host ({exact} bit for bit)")
