#!/usr/bin/env bash
# The C program on one trace: builds it (build.sh, unless ELF=path names a built image), runs
# it under QEMU (Cortex-M4F, mps2-an386) on the trace and fails unless every command is
# bit-identical to the host's. run.sh TRACE WORKDIR; prints the instructions per step through
# the C ABI. Needs gcc-arm-none-eabi and qemu-system-arm (apt), and a built `wlv` (WLV=path).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
wlv="${WLV:-$root/target/debug/wlv}"
trace="$(realpath "$1")"
work="$2"
mkdir -p "$work"
elf="${ELF:-$work/c.elf}"
if [[ -z ${ELF:-} ]]; then "$here/build.sh" "$elf"; fi
timeout 300 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -display none -serial null -monitor none \
    -semihosting-config enable=on,target=native,arg="$trace" -icount shift=0 -kernel "$elf" \
    > "$work/c.out"
"$wlv" replay --trace "$trace" --compare "$work/c.out"
info() { awk -v k="$1" '$1 == "I" && $2 == k { print $3 }' "$work/c.out"; }
steps=$(info steps)
echo "c-qemu: $steps steps through the C ABI (supervised $(info supervised), course $(info course)), instructions per step: mean $(( $(info systick_ticks_total) * 40 / steps )), max $(( $(info systick_ticks_max_step) * 40 ))"
