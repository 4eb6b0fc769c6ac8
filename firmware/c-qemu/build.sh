#!/usr/bin/env bash
# Builds the C program against libwlv_ctrl_ffi.a: build.sh OUT.elf. The trace it replays is
# named on QEMU's command line (run.sh), so one image runs any trace.
# Needs gcc-arm-none-eabi (apt) and the thumbv7em-none-eabihf target (rustup).
set -euo pipefail
here="$(cd "$(dirname "$0")" && pwd)"
root="$(cd "$here/../.." && pwd)"
out="$1"
# tuned for the Cortex-M4 as the Rust firmware is (separate multiply and add: more instructions,
# fewer cycles than VMLA there)
(cd "$root" && CARGO_TARGET_THUMBV7EM_NONE_EABIHF_RUSTFLAGS="-C target-cpu=cortex-m4" \
    cargo build --quiet -p wlv-ctrl-ffi --profile ffi --target thumbv7em-none-eabihf)
lib="${CARGO_TARGET_DIR:-$root/target}/thumbv7em-none-eabihf/ffi/libwlv_ctrl_ffi.a"
flags=(-mcpu=cortex-m4 -mthumb -mfloat-abi=hard -mfpu=fpv4-sp-d16 -O2 -ffunction-sections
    -fdata-sections -ffreestanding -Wall -Wextra -Werror)
arm-none-eabi-gcc "${flags[@]}" -I "$root/crates/wlv-ctrl-ffi/include" -c "$here/main.c" -o "$out.main.o"
# -nostdlib: memcpy and memset come with the Rust library; --gc-sections drops what nothing
# calls, so the Rust panic handler's undefined symbol is an error only if a panic is reachable
arm-none-eabi-gcc "${flags[@]}" -nostdlib -T "$here/link.ld" -Wl,--gc-sections \
    -Wl,-z,noexecstack "$out.main.o" "$lib" -lgcc -o "$out"
