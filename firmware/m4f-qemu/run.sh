#!/usr/bin/env bash
# For each kind of software the bundled scenarios run (every mode, the inertial estimator, the
# whole stack on a course: dead reckoning, guidance, supervisor and controller; the supervisor
# through a stand-up): records a trace of a real run, runs it on the firmware under QEMU
# (Cortex-M4F, mps2-an386; one image, the trace read from the host) and fails unless every
# command is bit-identical to the host's and every step stays within the instruction budget;
# then runs the same trace from C through the C ABI (firmware/c-qemu), bit-identical too. First
# it proves that no panic is reachable from the robot's software. Needs qemu-system-arm,
# binutils-arm-none-eabi and gcc-arm-none-eabi (apt), the thumbv7em-none-eabihf target
# (rustup), and a built `wlv` (WLV=path, default target/debug/wlv).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
wlv="${WLV:-$root/target/debug/wlv}"
# a step over this fails the run; the targets below (max instructions a step, flash) are
# reported, met or not (docs/embedded.md has the figures and what is left to meet them)
budget=10000
work="$(mktemp -d)"
trap 'rm -rf "$work"' EXIT

# name | scenario | variant | from s | to s | target (max instructions a step, or -) | a --set
modes=(
    "attitude|terrain-2|attitude|1.5|3.999|4000"
    "skyhook-robust|terrain-2|skyhook-robust|1.5|3.999|4000"
    "ground-relative|terrain-2|ground-relative|1.5|3.999|-"
    "vmc|step-test|vmc|0.5|2.999|-"
    "vmc-ik|step-test|vmc-ik|0.5|2.999|-"
    "position|pitch-test|default|1.5|3.999|-"
    # the whole course from rest: dead reckoning and guidance from sensors alone
    "course|course-figure-eight|skyhook-robust|0|44.999|6000"
    "ahrs|terrain-2|skyhook-robust|1.5|3.999|-|controller.attitude_source=\"ahrs\""
    # the supervisor through a stand-up: the day from rest (passive), standing up at 0.5 s
    "supervisor|day|default|0|2.499|-|metrics.to_s=3"
    # a learned policy (docs/python.md): its MLP every 10th period on top of skyhook-robust,
    # with the robot's sensors and AHRS; the policy file goes to the MCU beside the trace
    "policy|learn-level|policy|1.5|3.999|-"
)
# the most instructions a step may take in the policy mode: a 1 kHz loop's 168,000 cycles at
# 168 MHz, at one instruction a cycle, less a margin for the drivers (others: $budget)
policy_budget=100000
flash_target=65536

# no panic path: an image whose panic handler is a symbol defined nowhere links only if no
# panic is reachable from the robot's software (src/bin/panic-never.rs)
echo "== firmware: no panic path in the robot's software"
if ! (cd "$here" && cargo build --release --quiet --bin panic-never); then
    echo "firmware: a panic is reachable from the robot's software (undefined symbol wlv_ctrl_can_panic)" >&2
    exit 1
fi
echo "firmware: panic-never image links: no panic is reachable from the trace's software (Robot: built, stepped), or the word codecs"

(cd "$here" && cargo build --release --quiet --bin wlv-m4f-qemu --bin footprint)
elf="${CARGO_TARGET_DIR:-$here/target}/thumbv7em-none-eabihf/release/wlv-m4f-qemu"
# the policy mode's image: the same program with `--features policy`, in a target directory of
# its own (one software type an image, so the other modes' counts are a robot firmware's)
policy_target="${CARGO_TARGET_DIR:-$here/target}/policy"
(cd "$here" && cargo build --release --quiet --features policy --target-dir "$policy_target" --bin wlv-m4f-qemu)
policy_elf="$policy_target/thumbv7em-none-eabihf/release/wlv-m4f-qemu"
read -r text data bss _ < <(arm-none-eabi-size "$elf" | tail -1)
# the robot's software alone (src/bin/footprint.rs: no trace reader, no semihosting)
read -r sw_text sw_data _ < <(arm-none-eabi-size "${elf%/*}/footprint" | tail -1)
c_elf="$work/c.elf"
"$root/firmware/c-qemu/build.sh" "$c_elf"
read -r c_text c_data c_bss _ < <(arm-none-eabi-size "$c_elf" | tail -1)

summary=()
failed=0
for m in "${modes[@]}"; do
    IFS='|' read -r name scenario variant from to target extra <<< "$m"
    echo "== firmware: $name ($scenario, $variant${extra:+, $extra})"
    run="$work/$name"
    # (a trace to replay, not a run to judge: its health is not checked)
    "$wlv" run "$scenario" --variant "$variant" --log-controller-io --set "duration_s=$(( ${to%.*} + 1 ))" --set metrics.from_s=0 --set metrics.health.check=false \
        ${extra:+--set "$extra"} --out "$run" --quiet > /dev/null
    trace="$work/$name.bin"
    # a policy mode: the run's policy, as the MCU reads it, beside the trace
    policy=()
    args="$trace"
    step_budget=$budget
    image=$elf
    if [[ $name == *policy* ]]; then
        image=$policy_elf
        policy=(--policy "$work/$name.policy")
        args="$trace,arg=$work/$name.policy"
        step_budget=$policy_budget
    fi
    "$wlv" replay "$run/$variant.mcap" --export-trace "$trace" --from-s "$from" --to-s "$to" \
        ${policy:+--export-policy "${policy[1]}"} > /dev/null
    if [[ $name == attitude ]]; then cp "$trace" "$here/trace.bin"; fi

    # QEMU never exits if the guest hangs: a timeout
    timeout 600 qemu-system-arm -M mps2-an386 -cpu cortex-m4 -display none -serial null -monitor none \
        -semihosting-config enable=on,target=native,arg="$args" -icount shift=0 -kernel "$image" > "$run/fw.out"

    # bit for bit against the host, on the trace's own software
    "$wlv" replay --trace "$trace" "${policy[@]}" --compare "$run/fw.out"

    # the same trace from C, through the C ABI (firmware/c-qemu), which has no policy mode
    c_max=0
    if [[ ${#policy[@]} == 0 ]]; then
        c_line=$(ELF="$c_elf" "$root/firmware/c-qemu/run.sh" "$trace" "$run/c" | tail -1)
        echo "$c_line"
        c_max=${c_line##* }
    fi

    info() { awk -v k="$1" '$1 == "I" && $2 == k { print $3 }' "$run/fw.out"; }
    steps=$(info steps)
    ticks=$(info systick_ticks_total)
    worst=$(info systick_ticks_max_step)
    # -icount shift=0: 1 instruction = 1 ns; SysTick runs at the MPS2's 25 MHz: 40 a tick
    mean_insns=$(( ticks * 40 / steps ))
    max_insns=$(( worst * 40 ))
    echo "firmware: $name: mode $(info mode), supervised $(info supervised), course $(info course), $steps steps, instructions per step: mean $mean_insns, max $max_insns (budget $step_budget)"
    echo "firmware: $name: software state $(info robot_bytes) B, stack high-water $(info stack_high_water_bytes) B"
    # a 1 kHz loop at 168 MHz (an STM32F405's clock) is 168,000 cycles; one instruction a cycle
    # is the M4's best case, so these shares are lower bounds
    loop_share=$(awk -v m="$mean_insns" -v x="$max_insns" 'BEGIN { printf "mean %.1f %%, max %.1f %%", 100 * m / 168000, 100 * x / 168000 }')
    echo "firmware: $name: share of a 1 kHz loop at 168 MHz (1 instruction a cycle): $loop_share"
    verdict=""
    if [[ $target != - ]]; then
        if (( max_insns <= target && c_max <= target )); then
            verdict=" (target $target, Rust and C: met)"
        else
            verdict=" (target $target, Rust and C: NOT met)"
        fi
    fi
    if [[ ${#policy[@]} == 0 ]]; then
        summary+=("$(printf '%-16s Rust mean %5d max %5d   C max %5d%s' "$name" "$mean_insns" "$max_insns" "$c_max" "$verdict")")
    else
        summary+=("$(printf '%-16s Rust mean %5d max %5d   (no C: the C ABI has no policy mode); 1 kHz at 168 MHz: %s' "$name" "$mean_insns" "$max_insns" "$loop_share")")
    fi
    if (( max_insns > step_budget )); then
        echo "firmware: $name: a step took $max_insns instructions, over the $step_budget budget" >&2
        failed=1
    fi
done

echo "== firmware: instructions per step"
printf '  %s\n' "${summary[@]}"
echo "== firmware: flash (code and constants, .text + .data): the robot's software alone $(( sw_text + sw_data )) B (target $flash_target B: $( (( sw_text + sw_data <= flash_target )) && echo met || echo NOT met)); the replay images (with the trace reader and semihosting): Rust $(( text + data )) B, C $(( c_text + c_data )) B; RAM .bss: Rust $bss B, C $c_bss B"
if (( failed )); then exit 1; fi
echo "== firmware ok"
