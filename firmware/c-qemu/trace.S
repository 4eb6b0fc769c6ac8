/* The trace the program replays, built into the image (TRACE is its path, from the Makefile). */
    .section .rodata.wlv_trace, "a"
    .balign 4
    .global wlv_trace
wlv_trace:
    .incbin TRACE
    .global wlv_trace_end
wlv_trace_end:
    .section .note.GNU-stack, "", %progbits
