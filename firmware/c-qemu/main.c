/* wlv-ctrl from C on a Cortex-M4F (QEMU mps2-an386): the controller of a recorded run, through
 * the C ABI of libwlv_ctrl_ffi.a, replays the run's trace (built into the image) and prints
 * every command as 30 hex words through semihosting, in the Rust firmware's format, for
 * `wlv replay --trace TRACE --compare OUTPUT` to check bit for bit against the host.
 * SysTick times each step (under `qemu -icount shift=0` one tick is 40 instructions). */
#include <stdint.h>
#include <stddef.h>
#include "wlv_ctrl.h"

extern const uint8_t wlv_trace[], wlv_trace_end[];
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

/* --- SysTick (the core's 24-bit down-counter) --- */
#define SYST_CSR (*(volatile uint32_t *)0xE000E010u)
#define SYST_RVR (*(volatile uint32_t *)0xE000E014u)
#define SYST_CVR (*(volatile uint32_t *)0xE000E018u)

#define MAX_STEPS 4000
static uint32_t results[MAX_STEPS][30];

static WlvController ctrl;
static WlvSupervisor sup;

int main(void) {
    const size_t bytes = (size_t)(wlv_trace_end - wlv_trace);
    WlvParams params;
    WlvError err;
    if (wlv_trace_params(wlv_trace, bytes, &params) != WLV_OK) {
        put("E the trace is not a wlv trace\n");
        quit(0);
    }
    if (wlv_controller_init(&ctrl, &params, &err) != WLV_OK) {
        put("E the trace's parameters are refused: ");
        put((const char *)err.message);
        put("\n");
        quit(0);
    }
    /* a supervised run's trace: its supervisor, and each record's operator request */
    int rc_sup = wlv_trace_supervisor_init(&sup, wlv_trace, bytes, &err);
    if (rc_sup != WLV_OK && rc_sup != WLV_NO_SUPERVISOR) {
        put("E the trace's supervisor is refused: ");
        put((const char *)err.message);
        put("\n");
        quit(0);
    }
    const int supervised = rc_sup == WLV_OK;
    SYST_RVR = 0x00FFFFFFu;
    SYST_CVR = 0;
    SYST_CSR = 0x5; /* core clock, enabled */
    uint32_t steps = 0, worst = 0;
    uint64_t total = 0;
    WlvSensors s;
    WlvSetpoint sp;
    while (steps < MAX_STEPS && wlv_trace_record(wlv_trace, bytes, steps, &s, &sp) == WLV_OK) {
        WlvCommand cmd;
        uint32_t request = WLV_REQUEST_NONE;
        if (supervised) wlv_trace_request(wlv_trace, bytes, steps, &request);
        uint32_t before = SYST_CVR;
        int rc = supervised ? wlv_supervisor_step(&sup, &ctrl, &s, &sp, request, &cmd)
                            : wlv_controller_step(&ctrl, &s, &sp, &cmd);
        uint32_t ticks = (before - SYST_CVR) & 0x00FFFFFFu;
        if (rc < 0) {
            put("E the controller's step failed\n");
            quit(0);
        }
        __builtin_memcpy(results[steps], &cmd, sizeof cmd);
        total += ticks;
        if (ticks > worst) worst = ticks;
        steps++;
    }
    for (uint32_t i = 0; i < steps; i++) {
        add("C ");
        add_dec(i);
        for (int w = 0; w < 30; w++) {
            add(" ");
            add_hex(results[i][w]);
        }
        add("\n");
        flush();
    }
    add("I steps ");
    add_dec(steps);
    add("\nI systick_ticks_total ");
    add_dec((uint32_t)total);
    add("\nI systick_ticks_max_step ");
    add_dec(worst);
    add("\nI controller_bytes ");
    add_dec(sizeof ctrl);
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
