#!/usr/bin/env python3
"""Per-function instruction counts of the robot's step under QEMU.

    cargo build --release --bin wlv-m4f-qemu
    python3 profile.py target/thumbv7em-none-eabihf/release/wlv-m4f-qemu TRACE STEPS [> profile.txt]
    FOCUS=sincosf_fast,clamp_to python3 profile.py ELF TRACE STEPS   # also: who calls them (inlined chain)

(run.sh leaves the attitude mode's trace in trace.bin.)
Runs the ELF with QEMU's -d in_asm,exec,nochain, counts each translated block's executions
(only while inside `robot_step`, from its entry until the replay loop runs again) times its
instructions, and attributes every instruction to its innermost (inlined) function with
`arm-none-eabi-addr2line -i`. Prints instructions per step (STEPS: the trace's steps) per
function. Needs qemu-system-arm and binutils-arm-none-eabi; takes about half a minute."""
import re, subprocess, sys, collections
elf = sys.argv[1]
import os
# the function timed, and the replay loop it returns to (the C program's: STEP=wlv_robot_step
# MAIN=main, its library built with CARGO_PROFILE_FFI_DEBUG=true for the names)
STEP = os.environ.get("STEP", "wlv_m4f_qemu::robot_step")
MAIN = os.environ.get("MAIN", "wlv_m4f_qemu::__cortex_m_rt_main")
import tempfile
log = tempfile.mkstemp(suffix=".log")[1]
subprocess.run(["qemu-system-arm", "-M", "mps2-an386", "-cpu", "cortex-m4", "-display", "none",
                "-serial", "null", "-monitor", "none", "-semihosting-config", "enable=on,target=native,arg=" + sys.argv[2],
                "-icount", "shift=0", "-kernel", elf, "-d", "in_asm,exec,nochain", "-D", log],
               stdout=subprocess.DEVNULL, check=True)
blocks = {}   # tb start -> list of instruction addresses
execs = collections.Counter()
cur = None
nm = subprocess.run(["arm-none-eabi-nm", "-C", "--print-size", elf], capture_output=True, text=True).stdout
main_lo = main_hi = None
step_lo = set()
for l in nm.splitlines():
    p = l.split(maxsplit=3)
    if len(p) == 4 and p[3] == MAIN:
        main_lo = int(p[0], 16); main_hi = main_lo + int(p[1], 16)
    if len(p) == 4 and p[3] == STEP:
        # a generic step has one symbol a software type (with a policy, without)
        step_lo.add(int(p[0], 16))
inside = False
with open(log, errors="replace") as f:
    for line in f:
        if line.startswith("IN:"):
            cur = None
            continue
        m = re.match(r"^0x([0-9a-f]{8}):", line)
        if m:
            a = int(m.group(1), 16)
            if cur is None:
                cur = a
                blocks[cur] = []
            blocks[cur].append(a)
            continue
        if not line.strip():
            cur = None
            continue
        m = re.match(r"^Trace \d+: 0x[0-9a-f]+ \[[0-9a-f]+/([0-9a-f]+)/", line)
        if m:
            pc = int(m.group(1), 16)
            if pc in step_lo:
                inside = True
            elif main_lo <= pc < main_hi:
                inside = False
            if inside:
                execs[pc] += 1
import os
os.remove(log)
per_addr = collections.Counter()
for tb, n in execs.items():
    for a in blocks.get(tb, []):
        per_addr[a] += n
addrs = sorted(per_addr)
res = subprocess.run(["arm-none-eabi-addr2line", "-a", "-i", "-f", "-C", "-e", elf],
                     input="\n".join(hex(a) for a in addrs) + "\n", capture_output=True, text=True).stdout.splitlines()
names = {}
chains = collections.defaultdict(list)
cur = None
for k, line in enumerate(res):
    if re.match(r"^0x[0-9a-f]+$", line):
        cur = int(line, 16)
        names[cur] = None
    elif cur is not None and (k % 1 == 0) and not line.startswith("/") and not line.startswith("??:") and not re.match(r"^[a-z_./]*:[0-9?]", line):
        chains[cur].append(line)
        if names[cur] is None:
            names[cur] = line
for a in addrs:
    if names.get(a) is None:
        names[a] = "?"
tot = collections.Counter()
for a, n in per_addr.items():
    tot[names[a]] += n
steps = int(sys.argv[3]) if len(sys.argv) > 3 else 1
total = sum(tot.values())
print(f"total {total} instructions, {total/steps:.0f} per step over {steps} steps")
for name, n in tot.most_common(40):
    print(f"{n/steps:8.1f}  {name[:150]}")

import os
for focus in filter(None, os.environ.get("FOCUS", "").split(",")):
    print(f"-- {focus}, by caller:")
    pairs = collections.Counter()
    for a, n in per_addr.items():
        c = chains.get(a, [])
        if c and focus in c[0]:
            pairs[" <- ".join(x[:70] for x in c[1:int(os.environ.get("DEPTH", "3"))])] += n
    for k2, n in pairs.most_common(15):
        print(f"  {n/steps:8.1f}  {k2}")
