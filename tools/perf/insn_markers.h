// Marker instructions for the instruction-counting QEMU plugin (tools/perf/insn_plugin.c).
// FS_INSN_MARK(b) switches the plugin's count to bucket b (0..31; 0 is "outside"): on aarch64 it
// is `hint #(96 + b)`, an unallocated hint (96..127) that every Armv8 CPU executes as a NOP;
// elsewhere it is only a compiler barrier. The "memory" clobber keeps loads, stores and calls on their side.
#pragma once

#if defined(__aarch64__)
#define FS_INSN_MARK(b) asm volatile("hint #(96 + %0)" ::"i"(b) : "memory")
#else
#define FS_INSN_MARK(b) asm volatile("" ::"i"(b) : "memory")
#endif
