/*
 * libinsn.so: a QEMU TCG plugin that counts executed guest instructions, split into buckets by
 * marker instructions in the guest program (tools/perf/insn_markers.h).
 *
 *   qemu-aarch64 -plugin ./libinsn.so[,out=FILE] -L / PROGRAM ...
 *
 * Counting: each translated block adds its instruction count to `total` inline (no call per
 * block or per instruction). Markers: `hint #(96 + b)` (an unallocated hint, a NOP on every
 * Armv8 CPU) switches the count to bucket b (0..31); bucket 0 is everything outside a marked
 * region. A marker gets an execution callback that works out how many instructions ran up to it
 * (the inline add counted its whole block at the block's start) and charges them to the bucket
 * that was current. Exact for a single-threaded guest whose blocks run to their end (a fault in
 * the middle of a block would count the rest of it); threads share the counters.
 *
 * Output at exit, one line each, to FILE or to QEMU's log (stderr):
 *   insn total N
 *   insn bucket B N marks M          (buckets that were entered or counted anything)
 *
 * Built for the host against qemu-plugin.h from Debian's qemu source (tools/perf/run.sh):
 *   cc -O2 -shared -fPIC -I DIR_WITH_QEMU_PLUGIN_H -o libinsn.so insn_plugin.c
 */
#include <inttypes.h>
#include <qemu-plugin.h>
#include <stdint.h>
#include <stdio.h>
#include <string.h>

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

enum { kBuckets = 32, kMarkerBase = 96 };
/* HINT #imm: 0xd503201f | imm << 5 (HINT #0 is NOP). */
#define MARKER_INSN(b) (0xd503201fu | ((uint32_t)(kMarkerBase + (b)) << 5))

static uint64_t total;          /* instructions of every block entered */
static uint64_t at_last_marker; /* instructions executed up to the last marker */
static unsigned current;        /* bucket being counted */
static uint64_t bucket[kBuckets];
static uint64_t marks[kBuckets];
static char out_path[4096];

/* udata: bucket in the low 5 bits, the number of instructions of the block from the marker to
 * the block's end (the marker included) above them. */
static void on_marker(unsigned int vcpu_index, void *udata)
{
    (void)vcpu_index;
    const uintptr_t v = (uintptr_t)udata;
    const uint64_t now = total - (uint64_t)(v >> 5);
    bucket[current] += now - at_last_marker;
    at_last_marker = now;
    current = (unsigned)(v & 31u);
    marks[current]++;
}

static void on_translate(qemu_plugin_id_t id, struct qemu_plugin_tb *tb)
{
    (void)id;
    const size_t n = qemu_plugin_tb_n_insns(tb);
    qemu_plugin_register_vcpu_tb_exec_inline(tb, QEMU_PLUGIN_INLINE_ADD_U64, &total, n);
    for (size_t i = 0; i < n; i++) {
        struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
        if (qemu_plugin_insn_size(insn) != 4) continue;
        uint32_t word;
        memcpy(&word, qemu_plugin_insn_data(insn), sizeof word);
        /* 96 is a multiple of 32: hint #96..#127 differ from #96 in the low 5 bits of imm. */
        if ((word & ~(0x1fu << 5)) != MARKER_INSN(0)) continue;
        const uintptr_t b = (word >> 5) & 0x1fu;
        qemu_plugin_register_vcpu_insn_exec_cb(insn, on_marker, QEMU_PLUGIN_CB_NO_REGS,
                                               (void *)(b | (uintptr_t)(n - i) << 5));
    }
}

static void report(qemu_plugin_id_t id, void *p)
{
    (void)id;
    (void)p;
    bucket[current] += total - at_last_marker;
    at_last_marker = total;
    char text[4096];
    int len = snprintf(text, sizeof text, "insn total %" PRIu64 "\n", total);
    for (unsigned b = 0; b < kBuckets && len > 0 && (size_t)len < sizeof text; b++) {
        if (bucket[b] == 0 && marks[b] == 0) continue;
        len += snprintf(text + len, sizeof text - (size_t)len,
                        "insn bucket %u %" PRIu64 " marks %" PRIu64 "\n", b, bucket[b], marks[b]);
    }
    FILE *f = out_path[0] ? fopen(out_path, "w") : NULL;
    if (f != NULL) {
        fputs(text, f);
        fclose(f);
    } else {
        qemu_plugin_outs(text);
    }
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info,
                                           int argc, char **argv)
{
    if (info->target_name == NULL || strcmp(info->target_name, "aarch64") != 0) {
        fprintf(stderr, "libinsn: the markers are aarch64 instructions; target is %s\n",
                info->target_name ? info->target_name : "unknown");
        return -1;
    }
    for (int i = 0; i < argc; i++) {
        if (strncmp(argv[i], "out=", 4) == 0) {
            snprintf(out_path, sizeof out_path, "%s", argv[i] + 4);
        } else {
            fprintf(stderr, "libinsn: unknown argument %s (only out=FILE)\n", argv[i]);
            return -1;
        }
    }
    qemu_plugin_register_vcpu_tb_trans_cb(id, on_translate);
    qemu_plugin_register_atexit_cb(id, report, NULL);
    return 0;
}
