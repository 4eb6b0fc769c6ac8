/* wlv-ctrl from C on a Cortex-M4F (QEMU mps2-an386): the robot's whole software of a recorded
 * run (its controller in any mode, its supervisor, its course with guidance and dead reckoning,
 * all from the trace's header), through the C ABI of libwlv_ctrl_ffi.a, runs over the run's
 * records and prints every command as 30 hex words through semihosting, in the Rust firmware's
 * format, for `wlv replay --trace TRACE --compare OUTPUT` to check bit for bit against the host.
 * The trace is read from the host a record at a time (semihosting SYS_OPEN, SYS_READ); its path
 * is the image's command line (`qemu ... -semihosting-config enable=on,target=native,arg=TRACE`).
 * SysTick times each step (under `qemu -icount shift=0` one tick is 40 instructions). */
#include <stdint.h>
#include <stddef.h>
#include "wlv_ctrl.h"

extern uint32_t _data_load[], _data_start[], _data_end[], _bss_start[], _bss_end[], _stack_top[];
/* --- semihosting (ARM's debug channel: QEMU prints to its stdout) --- */
static int semihost(int op, const void *arg) {
    register int r0 __asm__("r0") = op;
    register const void *r1 __asm__("r1") = arg;
    __asm__ volatile("bkpt 0xab" : "+r"(r0) : "r"(r1) : "memory");
    return r0;
}
/* the host's stdout, as the Rust firmware writes to it (SYS_OPEN ":tt" for writing) */
static int out_handle = -1;
static void put(const char *s) {
    size_t n = 0;
    while (s[n]) n++;
    if (out_handle < 0) {
        static const char tt[] = ":tt";
        const uintptr_t open_args[3] = {(uintptr_t)tt, 4, 3};
        out_handle = semihost(0x01, open_args);
    }
    const uintptr_t write_args[3] = {(uintptr_t)out_handle, (uintptr_t)s, n};
    semihost(0x05, write_args); /* SYS_WRITE */
}
static void quit(int ok) { /* SYS_EXIT: application exit (status 0) or run-time error */
    semihost(0x18, (const void *)(uintptr_t)(ok ? 0x20026 : 0x20023));
    for (;;) {
    }
}

/* --- a line buffer --- */
static char line[400];
static size_t len;
static void add(const char *s) {
    while (*s && len < sizeof line - 1) line[len++] = *s++;
}
static void add_hex(uint32_t w) {
    static const char digits[] = "0123456789abcdef";
    for (int i = 7; i >= 0 && len < sizeof line - 1; i--) line[len++] = digits[(w >> (4 * i)) & 0xf];
}
static void add_dec(uint32_t v) {
    char buf[11];
    int n = 0;
    do {
        buf[n++] = (char)('0' + v % 10);
        v /= 10;
    } while (v && n < 10);
    while (n && len < sizeof line - 1) line[len++] = buf[--n];
}
static void flush(void) {
    line[len] = 0;
    put(line);
    len = 0;
}

/* --- the host's files --- */
/* the image's command line (SYS_GET_CMDLINE) into buf, NUL-terminated; 0 if there is none */
static int command_line(char *buf, uint32_t size) {
    uintptr_t block[2] = {(uintptr_t)buf, size - 1};
    if (semihost(0x15, block) != 0 || block[1] == 0) return 0;
    buf[block[1]] = 0;
    return 1;
}
/* fills buf from the file (SYS_READ returns how many bytes it did not read); 0 at its end */
static int read_exact(int handle, void *buf, uint32_t n) {
    uint8_t *at = buf;
    while (n) {
        const uintptr_t args[3] = {(uintptr_t)handle, (uintptr_t)at, n};
        const uint32_t read = n - (uint32_t)semihost(0x06, args);
        if (read == 0 || read > n) return 0;
        at += read;
        n -= read;
    }
    return 1;
}

/* --- SysTick (the core's 24-bit down-counter) --- */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

static WlvRobot robot;
static uint8_t header[WLV_TRACE_HEADER_BYTES];

static void fail(const char *why, const WlvError *err) {
    put("E ");
    put(why);
    if (err) put((const char *)err->message);
    put("\n");
    quit(0);
}

/* `C <step> <30 hex words>` */
static void print_command(uint32_t step, const WlvCommand *cmd) {
    uint32_t words[30];
    __builtin_memcpy(words, cmd, sizeof words);
    add("C ");
    add_dec(step);
    for (int w = 0; w < 30; w++) {
        add(" ");
        add_hex(words[w]);
    }
    add("\n");
    flush();
}

int main(void) {
    static char path[256];
    if (!command_line(path, sizeof path)) fail("no trace: give its path as the command line", 0);
    uint32_t n = 0;
    while (path[n]) n++;
    const uintptr_t open_args[3] = {(uintptr_t)path, 1 /* "rb" */, n};
    const int handle = semihost(0x01, open_args);
    if (handle < 0) fail("cannot open the trace named on the command line", 0);
    if (!read_exact(handle, header, sizeof header)) fail("the trace is shorter than a header", 0);
    WlvError err;
    /* the header alone: the records are read one at a time below */
    if (wlv_robot_init_trace(&robot, header, sizeof header, &err) != WLV_OK)
        fail("the trace's software is refused: ", &err);
    uint32_t count = 0;
    wlv_trace_count(header, sizeof header, &count);
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 0x5; /* core clock, enabled */
    uint32_t steps = 0, worst = 0;
    uint64_t total = 0;
    WlvRobotInput input; /* a record is a WlvRobotInput word for word (little-endian) */
    WlvCommand cmd;
    while (steps < count && read_exact(handle, &input, sizeof input)) {
        uint32_t before = SYST_CVR;
        /* the motor loop's step: the command alone (wlv_robot_output has the report) */
        int rc = wlv_robot_step_command(&robot, &input, &cmd);
        uint32_t ticks = (before - SYST_CVR) & 0x00FFFFFFu;
        if (rc < 0) fail("the robot's step failed", 0);
        total += ticks;
        if (ticks > worst) worst = ticks;
        print_command(steps, &cmd);
        steps++;
    }
    WlvRobotOutput out;
    wlv_robot_output(&robot, &out);
    const uint32_t course = out.has_guidance, supervised = out.has_supervisor;
    if (steps < count) fail("the trace ends before its header's record count", 0);
    add("I steps ");
    add_dec(steps);
    add("\nI supervised ");
    add_dec(supervised);
    add("\nI course ");
    add_dec(course);
    add("\nI systick_ticks_total ");
    add_dec((uint32_t)total);
    add("\nI systick_ticks_max_step ");
    add_dec(worst);
    add("\nI robot_bytes ");
    add_dec(sizeof robot);
    add("\n");
    flush();
    quit(1);
    return 0;
}

/* --- start-up: the vector table, data and bss, the FPU on --- */
void reset_handler(void) {
    for (uint32_t *src = _data_load, *dst = _data_start; dst < _data_end;) *dst++ = *src++;
    for (uint32_t *dst = _bss_start; dst < _bss_end;) *dst++ = 0;
    /* CPACR: full access to CP10 and CP11 (the FPU) before any float instruction */
    *(volatile uint32_t *)0xE000ED88u |= 0xFu << 20;
    __asm__ volatile("dsb\n isb");
    main();
    quit(0);
}

static void fault_handler(void) {
    put("E fault\n");
    quit(0);
}

__attribute__((section(".vectors"), used)) static void (*const vectors[16])(void) = {
    (void (*)(void))_stack_top, reset_handler, fault_handler, fault_handler, fault_handler,
    fault_handler, fault_handler, 0, 0, 0, 0, fault_handler, fault_handler, 0, fault_handler,
    fault_handler,
};
