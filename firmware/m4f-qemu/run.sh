#!/usr/bin/env bash
# Builds the firmware with a fresh trace, runs it under QEMU (Cortex-M4F, mps2-an386), and fails
# unless every command is bit-identical to the host's and a controller step stays within its
# instruction budget. Needs qemu-system-arm and binutils-arm-none-eabi (apt), the
# thumbv7em-none-eabihf target (rustup), and a built `wlv` (WLV=path, default target/debug/wlv).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
wlv="${WLV:-$root/target/debug/wlv}"
budget=10000
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# 1. a trace of a real run: terrain 2, attitude mode, 2.5 s at 1 kHz from t = 1.5 s
"$wlv" run terrain-2 --variant attitude --log-controller-io --set duration_s=4 --out "$work/run" --quiet > /dev/null
"$wlv" replay "$work/run/attitude.mcap" --export-trace "$here/trace.bin" --from-s 1.5 --to-s 3.999

# 2. the firmware
(cd "$here" && cargo build --release --quiet)
elf="$here/target/thumbv7em-none-eabihf/release/wlv-m4f-qemu"

# 3. run it (QEMU never exits if the guest hangs: a timeout)
timeout 300 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -display none -serial null -monitor none \
    -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" > "$work/fw.out"

# 4. bit for bit against the host
"$wlv" replay --trace "$here/trace.bin" --compare "$work/fw.out"

# 5. size and cost
info() { awk -v k="$1" '$1 == "I" && $2 == k { print $3 }' "$work/fw.out"; }
steps=$(info steps)
ticks=$(info systick_ticks_total)
worst=$(info systick_ticks_max_step)
# -icount shift=0: 1 instruction = 1 ns; SysTick runs at the MPS2's 25 MHz: 40 instructions a tick
mean_insns=$(( ticks * 40 / steps ))
max_insns=$(( worst * 40 ))
read -r text data bss _ < <(arm-none-eabi-size "$elf" | tail -1)
trace=$(info trace_bytes)
echo "firmware: text $text B (of which the trace $trace B, code and constants $(( text - trace )) B), data $data B, bss $bss B (of which the result table $(( steps > 0 ? 4000 * 30 * 4 : 0 )) B)"
echo "firmware: controller state $(info controller_state_bytes) B, stack high-water $(info stack_high_water_bytes) B"
echo "firmware: $steps steps, instructions per controller step: mean $mean_insns, max $max_insns (budget $budget)"
if (( max_insns > budget )); then
    echo "firmware: a controller step took $max_insns instructions, over the $budget budget" >&2
    exit 1
fi
echo "== firmware ok"
