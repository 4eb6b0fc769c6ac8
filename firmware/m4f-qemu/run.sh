#!/usr/bin/env bash
# For each controller the bundled scenarios run (every mode, the inertial estimator, steering on
# a course, the supervisor through a stand-up): records a trace of a real run, builds the firmware with it, runs it under QEMU
# (Cortex-M4F, mps2-an386), and fails unless every command is bit-identical to the host's and
# every controller step stays within the instruction budget; then runs the same trace from C
# through the C ABI (firmware/c-qemu), bit-identical too. First it proves that no panic is
# reachable from the controller. Needs qemu-system-arm, binutils-arm-none-eabi and
# gcc-arm-none-eabi (apt), the thumbv7em-none-eabihf target (rustup), and a built `wlv`
# (WLV=path, default target/debug/wlv). `trace.bin` (the image's default trace) is the attitude
# trace.
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
wlv="${WLV:-$root/target/debug/wlv}"
budget=10000
target=4000
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# name | scenario | variant | from s | to s (2.5 s at 1 kHz, past the start-up) | a --set
modes=(
    "attitude|terrain-2|attitude|1.5|3.999"
    "skyhook-robust|terrain-2|skyhook-robust|1.5|3.999"
    "ground-relative|terrain-2|ground-relative|1.5|3.999"
    "vmc|step-test|vmc|0.5|2.999"
    "vmc-ik|step-test|vmc-ik|0.5|2.999"
    "position|pitch-test|default|1.5|3.999"
    "steering|course-figure-eight|skyhook-robust|1.5|3.999"
    "ahrs|terrain-2|skyhook-robust|1.5|3.999|controller.attitude_source=\"ahrs\""
    # the supervisor through a stand-up: the day from rest (passive), standing up at 0.5 s
    "supervisor|day|default|0|2.499|metrics.to_s=3"
)
# modes whose max must meet the instruction target (the README's recommended controller and
# the thesis's)
targeted=" attitude skyhook-robust "

# no panic path: an image whose panic handler is a symbol defined nowhere links only if no
# panic is reachable from the controller (src/bin/panic-never.rs)
echo "== firmware: no panic path in the controller"
if ! (cd "$here" && cargo build --release --quiet --bin panic-never); then
    echo "firmware: a panic is reachable from the controller (undefined symbol wlv_ctrl_can_panic)" >&2
    exit 1
fi
echo "firmware: panic-never image links: no panic is reachable from Controller::new, step, or the word codecs"

summary=()
failed=0
for m in "${modes[@]}"; do
    IFS='|' read -r name scenario variant from to extra <<< "$m"
    echo "== firmware: $name ($scenario, $variant${extra:+, $extra})"
    run="$work/$name"
    "$wlv" run "$scenario" --variant "$variant" --log-controller-io --set "duration_s=$(( ${to%.*} + 1 ))" --set metrics.from_s=0 \
        ${extra:+--set "$extra"} --out "$run" --quiet > /dev/null
    trace="$work/$name.bin"
    "$wlv" replay "$run/$variant.mcap" --export-trace "$trace" --from-s "$from" --to-s "$to" > /dev/null
    if [[ $name == attitude ]]; then cp "$trace" "$here/trace.bin"; fi

    (cd "$here" && WLV_TRACE="$trace" cargo build --release --quiet --bin wlv-m4f-qemu)
    elf="${CARGO_TARGET_DIR:-$here/target}/thumbv7em-none-eabihf/release/wlv-m4f-qemu"
    # QEMU never exits if the guest hangs: a timeout
    timeout 300 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -display none -serial null -monitor none \
        -semihosting-config enable=on,target=native -icount shift=0 -kernel "$elf" > "$run/fw.out"

    # bit for bit against the host, on the trace's own controller
    "$wlv" replay --trace "$trace" --compare "$run/fw.out"

    # the same trace from C, through the C ABI (firmware/c-qemu; a supervised trace through
    # its supervisor functions)
    "$root/firmware/c-qemu/run.sh" "$trace" "$run/c"

    info() { awk -v k="$1" '$1 == "I" && $2 == k { print $3 }' "$run/fw.out"; }
    steps=$(info steps)
    ticks=$(info systick_ticks_total)
    worst=$(info systick_ticks_max_step)
    # -icount shift=0: 1 instruction = 1 ns; SysTick runs at the MPS2's 25 MHz: 40 a tick
    mean_insns=$(( ticks * 40 / steps ))
    max_insns=$(( worst * 40 ))
    read -r text data bss _ < <(arm-none-eabi-size "$elf" | tail -1)
    tr=$(info trace_bytes)
    echo "firmware: $name: mode $(info mode), $steps steps, instructions per controller step: mean $mean_insns, max $max_insns (budget $budget)"
    echo "firmware: $name: flash: code and constants $(( text - tr )) B (+ the trace $tr B), RAM: data $data B, bss $bss B (of which the result table $(( 4000 * 30 * 4 )) B), controller state $(info controller_state_bytes) B, stack high-water $(info stack_high_water_bytes) B"
    verdict=""
    if [[ $targeted == *" $name "* ]]; then
        if (( max_insns <= target )); then verdict=" (target $target: met)"; else verdict=" (target $target: not met)"; fi
    fi
    summary+=("$(printf '%-16s mean %5d  max %5d%s' "$name" "$mean_insns" "$max_insns" "$verdict")")
    if (( max_insns > budget )); then
        echo "firmware: $name: a controller step took $max_insns instructions, over the $budget budget" >&2
        failed=1
    fi
done

echo "== firmware: instructions per controller step"
printf '  %s\n' "${summary[@]}"
if (( failed )); then exit 1; fi
echo "== firmware ok"
