#!/usr/bin/env bash
# Builds the firmware for a Cortex-M3, runs it in QEMU (lm3s6965evb, semihosting) and
# exits 0 only if every number is the host's bit for bit (analytic values and Monte Carlo
# alike). Prints code size and stack use.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
rustup target list --installed | grep -qx thumbv7m-none-eabi || rustup target add thumbv7m-none-eabi
command -v qemu-system-arm >/dev/null || { apt-get update -qq && apt-get install -y -qq qemu-system-arm; }

(cd "$here" && cargo build --release --quiet)
elf="$here/target/thumbv7m-none-eabi/release/vibro-firmware"
device=$(mktemp)
host=$(mktemp)
timeout 300 qemu-system-arm -cpu cortex-m3 -machine lm3s6965evb -nographic \
  -semihosting-config enable=on,target=native -kernel "$elf" > "$device" 2>/dev/null
(cd "$root" && cargo run --profile opt-test --quiet --example embedded_reference) > "$host"
cat "$device"
echo "# code size (bytes):"
size -A "$elf" | awk '$1 ~ /^\.(vector_table|text|rodata|data|bss)$/ { printf "#   %-14s %8d\n", $1, $2 }'
python3 "$root/examples/compare_outputs.py" "$host" "$device" "firmware"
