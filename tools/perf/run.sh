#!/usr/bin/env bash
# Instructions per frame of the per-frame pipeline on aarch64, counted by a QEMU TCG plugin, and
# the Raspberry Pi 4 frame time they suggest. Run through `tools/dev insn-count` (which installs
# qemu-user and cross-builds first):
#   tools/perf/run.sh BUILD_DIR [N]        (default N = 100; runs N and 2N frames)
# Per frame = (count over 2N frames - count over N frames) / N: start-up, the warm-up of the mean
# window and the first translations cancel. Cached in build/insn-count/: the qemu source's plugin
# header (Debian ships no built plugins and no header package) and the plugin.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
build=${1:?build dir (build/rpi4-release)}
n=${2:-100}
out=$repo/build/insn-count
tool=$build/tools/perf/fs_pipeline_count
mkdir -p "$out"
step() { echo "insn-count: $*"; }
[ -x "$tool" ] || { echo "insn-count: $tool missing (tools/dev cross)" >&2; exit 1; }
command -v qemu-aarch64 >/dev/null || { echo "insn-count: no qemu-aarch64 (apt-get install qemu-user)" >&2; exit 1; }
# qemu-user-static is built without plugin support; the dynamic qemu-user has it.
qemu-aarch64 -h | grep -q -- '^-plugin' || { echo "insn-count: this qemu-aarch64 takes no -plugin" >&2; exit 1; }

# --- 1. qemu-plugin.h from the source package of the installed qemu-user, once ------------------
srcver=$(dpkg-query -W -f='${source:Version}' qemu-user)
hdr=$out/qemu-$srcver/qemu-plugin.h
if [ ! -f "$hdr" ]; then
  step "fetching the qemu $srcver source for qemu-plugin.h"
  apt=$out/apt
  rm -rf "$apt" && mkdir -p "$apt/lists/partial" "$apt/parts" "$apt/src"
  # deb-src twins of this machine's Debian entries for its release (no change to its apt setup).
  codename=$(. /etc/os-release && echo "$VERSION_CODENAME")
  release="(^|[[:space:]])$codename(-updates|-security)?([[:space:]]|$)"
  for f in /etc/apt/sources.list.d/*.sources; do
    [ -f "$f" ] || continue
    awk -v RS= -v ORS='\n\n' -v re="$release" \
      '{ if (match($0, /Suites:[^\n]*/) && substr($0, RSTART + 7, RLENGTH - 7) ~ re) print }' "$f" |
      sed 's/^Types:.*/Types: deb-src/'
  done > "$apt/parts/src.sources"
  grep -hE "^deb[[:space:]]+(\[[^]]*\][[:space:]]+)?[^[:space:]]+[[:space:]]+$codename(-updates|-security)?([[:space:]]|$)" \
    /etc/apt/sources.list /etc/apt/sources.list.d/*.list 2>/dev/null | sed 's/^deb/deb-src/' > "$apt/src.list" || true
  opts=(-o "Dir::Etc::SourceList=$apt/src.list" -o "Dir::Etc::SourceParts=$apt/parts"
        -o "Dir::State::Lists=$apt/lists" -o Dir::Cache::pkgcache= -o Dir::Cache::srcpkgcache=)
  if ! apt-get "${opts[@]}" update -qq > "$apt/log" 2>&1 ||
     ! (cd "$apt/src" && apt-get "${opts[@]}" source --download-only "qemu=$srcver") >> "$apt/log" 2>&1; then
    grep -v unsandboxed "$apt/log" >&2
    echo "insn-count: cannot download the qemu $srcver source (apt-get source, deb-src of $codename)" >&2
    exit 1
  fi
  origs=("$apt/src"/qemu_*.orig.tar.*)
  orig=${origs[0]}
  mkdir -p "$(dirname "$hdr")"
  tar -xf "$orig" -O --wildcards '*/include/qemu/qemu-plugin.h' > "$hdr.tmp"
  grep -q QEMU_PLUGIN_VERSION "$hdr.tmp" || { echo "insn-count: no qemu-plugin.h in $orig" >&2; exit 1; }
  mv "$hdr.tmp" "$hdr"
  rm -rf "$apt"  # 24 MB of source; only the header is kept
fi

# --- 2. The plugin, and a check that it counts exactly ------------------------------------------
plugin=$out/libinsn.so
if [ ! -f "$plugin" ] || [ "$here/insn_plugin.c" -nt "$plugin" ] || [ "$hdr" -nt "$plugin" ]; then
  step "building the plugin"
  cc -std=c11 -O2 -shared -fPIC -Wall -Wextra -Werror -I"$(dirname "$hdr")" \
    -o "$plugin" "$here/insn_plugin.c"
fi
# Bucket 1: the marker, the mov and 1000 x (subs, b.ne) = 2002 instructions; bucket 31 (the
# last marker, hint #127): the marker and a mov.
cat > "$out/check.c" <<'EOF'
int main(void) {
  __asm__ volatile("hint #97\n mov x0, #1000\n 1: subs x0, x0, #1\n b.ne 1b\n hint #96"
                   ::: "x0", "cc", "memory");
  __asm__ volatile("hint #127\n mov x0, #1\n hint #96" ::: "x0", "memory");
  return 0;
}
EOF
aarch64-linux-gnu-gcc -O2 -static -o "$out/check" "$out/check.c"
qemu-aarch64 -plugin "$plugin,out=$out/check.txt" "$out/check"
grep -qx 'insn bucket 1 2002 marks 1' "$out/check.txt" &&
  grep -qx 'insn bucket 31 2 marks 1' "$out/check.txt" || {
  echo "insn-count: the plugin miscounts a known loop:" >&2; cat "$out/check.txt" >&2; exit 1; }
step "plugin check passed (a 2002-instruction loop and the last bucket counted exactly)"

# --- 3. N and 2N frames ----------------------------------------------------------------------------
for frames in "$n" $((2 * n)); do
  step "fs_pipeline_count --frames $frames under qemu-aarch64 -plugin"
  t0=$(date +%s.%N)
  qemu-aarch64 -plugin "$plugin,out=$out/count-$frames.txt" -L / "$tool" --frames "$frames" \
    > "$out/run-$frames.txt"
  printf 'insn-count:   %.1f s; %s\n' "$(awk "BEGIN{print $(date +%s.%N) - $t0}")" \
    "$(grep '^frames' "$out/run-$frames.txt")"
done

# --- 4. Per frame, and the Pi 4 estimate ----------------------------------------------------------
ghz=1.5
report=$out/insn-count.txt
{
  echo "aarch64 instructions per 640x480 frame (($((2 * n)) frames - $n frames) / $n), and the"
  echo "Raspberry Pi 4 time they suggest: Cortex-A72 at $ghz GHz, IPC 1.0 to 1.5 assumed (an"
  echo "estimate, not a measurement; 33.3 ms is the frame period at 30 fps)"
  echo
  printf '%-22s %14s %12s %12s %9s\n' stage insn/frame "ms IPC 1.0" "ms IPC 1.5" "%33ms@1.0"
  awk -v n="$n" -v ghz="$ghz" '
    function row(label, per) {
      ms = per / (ghz * 1e9) * 1e3
      printf "%-22s %14.0f %12.2f %12.2f %8.1f%%\n", label, per, ms, ms / 1.5, ms / 33.333 * 100
    }
    FNR == 1 { file++ }
    file == 1 && $1 == "bucket" { sub(":", "", $3); name[$2] = $3 }
    file >= 2 && $1 == "insn" && $2 == "bucket" { count[file, $3] = $4 }
    END {
      for (k = 1; k <= 31; k++) {
        per[k] = (count[3, k] - count[2, k]) / n
        if (k in name) row(name[k], per[k])
        if (k >= 3 && k <= 7) stages += per[k]  # 8 (RGB888 to I420) is no pipeline stage
        if (k >= 9 && k <= 21) tracker += per[k]
      }
      row("sum_of_stages_3-7", stages)
      row("sum_of_9-21", tracker)  # the analyzer (bucket 1) but its glue
    }' "$out/run-$n.txt" "$out/count-$n.txt" "$out/count-$((2 * n)).txt"
} | tee "$report"
echo "insn-count: written to ${report#"$repo"/}"
