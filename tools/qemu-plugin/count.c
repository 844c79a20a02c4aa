// SPDX-License-Identifier: MIT
/* Instruction counting for qemu-user and qemu-system (plugin API version 1, QEMU 7.2): the guest instructions
 * executed, and, for each `range=START-END` argument ([START, END), addresses as `nm` prints them, hexadecimal with
 * or without 0x), the instructions executed inside it and how often its first instruction ran (a function's
 * calls). Printed at exit through qemu_plugin_outs, which needs `-d plugin` (and `-D FILE` for a file):
 *   qemu-arm -d plugin -D log -plugin libcount.so,range=0x1234-0x1300 prog
 *   insns 123456
 *   range 0x1234-0x1300 insns 789 entries 12
 * With `profile=START-END` (one range) it also prints, per instruction address executed inside it, how often it ran:
 *   pc 0x1240 count 30   (for a per-line profile: addresses to source lines with addr2line)
 * Every instruction gets its own inline counter add, not one per translated block, so a block left early (an
 * exception, a semihosting call) is still counted exactly. One vCPU is assumed: the adds are not atomic. */
#include <glib.h>
#include <inttypes.h>
#include <stdio.h>

#include <qemu-plugin.h>

QEMU_PLUGIN_EXPORT int qemu_plugin_version = QEMU_PLUGIN_VERSION;

typedef struct {
  uint64_t start, end;
  uint64_t insns, entries;
} Range;

enum { max_ranges = 64 };
static Range ranges[max_ranges];
static int range_count;
static uint64_t insns;
static Range profile;               /* profile.end == 0: none */
static uint64_t *profile_counts;    /* one per halfword of the profile range (Thumb instructions are 2 or 4 bytes) */

static void translate_block(qemu_plugin_id_t id, struct qemu_plugin_tb *tb) {
  (void)id;
  const size_t n = qemu_plugin_tb_n_insns(tb);
  for (size_t i = 0; i < n; ++i) {
    struct qemu_plugin_insn *insn = qemu_plugin_tb_get_insn(tb, i);
    const uint64_t pc = qemu_plugin_insn_vaddr(insn);
    qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &insns, 1);
    if (pc >= profile.start && pc < profile.end)
      qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64,
                                                 &profile_counts[(pc - profile.start) / 2], 1);
    for (int r = 0; r < range_count; ++r) {
      if (pc < ranges[r].start || pc >= ranges[r].end) continue;
      qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &ranges[r].insns, 1);
      if (pc == ranges[r].start)
        qemu_plugin_register_vcpu_insn_exec_inline(insn, QEMU_PLUGIN_INLINE_ADD_U64, &ranges[r].entries, 1);
    }
  }
}

static void report(qemu_plugin_id_t id, void *user) {
  (void)id, (void)user;
  GString *out = g_string_new(NULL);
  g_string_append_printf(out, "insns %" PRIu64 "\n", insns);
  for (int r = 0; r < range_count; ++r)
    g_string_append_printf(out, "range 0x%" PRIx64 "-0x%" PRIx64 " insns %" PRIu64 " entries %" PRIu64 "\n",
                           ranges[r].start, ranges[r].end, ranges[r].insns, ranges[r].entries);
  for (uint64_t i = 0; profile.end != 0 && i < (profile.end - profile.start) / 2; ++i)
    if (profile_counts[i] != 0)
      g_string_append_printf(out, "pc 0x%" PRIx64 " count %" PRIu64 "\n", profile.start + 2 * i, profile_counts[i]);
  qemu_plugin_outs(out->str);
  g_string_free(out, TRUE);
}

/* "START-END" into a range; false when it is not two hexadecimal numbers with START < END. */
static bool parse_range(const char *text, Range *range) {
  char *end;
  range->start = g_ascii_strtoull(text, &end, 16);
  if (end == text || *end != '-') return false;
  const char *second = end + 1;
  range->end = g_ascii_strtoull(second, &end, 16);
  return end != second && *end == '\0' && range->start < range->end;
}

QEMU_PLUGIN_EXPORT int qemu_plugin_install(qemu_plugin_id_t id, const qemu_info_t *info, int argc, char **argv) {
  (void)info;
  for (int i = 0; i < argc; ++i) {
    if (g_str_has_prefix(argv[i], "profile=") && profile.end == 0 && parse_range(argv[i] + 8, &profile)) {
      profile_counts = g_new0(uint64_t, (profile.end - profile.start) / 2 + 1);
      continue;
    }
    if (!g_str_has_prefix(argv[i], "range=") || range_count == max_ranges ||
        !parse_range(argv[i] + 6, &ranges[range_count])) {
      fprintf(stderr, "count plugin: bad argument '%s' (range=START-END, hexadecimal, at most %d; profile=START-END, once)\n",
              argv[i], max_ranges);
      return -1;
    }
    ++range_count;
  }
  qemu_plugin_register_vcpu_tb_trans_cb(id, translate_block);
  qemu_plugin_register_atexit_cb(id, report, NULL);
  return 0;
}
