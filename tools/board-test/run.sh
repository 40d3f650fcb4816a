#!/usr/bin/env bash
# The emulated board-in-the-loop test: the cross-built fingersight .debs on Debian's arm64
# kernel under qemu-system-aarch64 -M virt, with gpio-sim for the GPIO chip and vivid / vimc for
# the cameras. Run through `tools/dev board-test` (which cross-builds and packages first).
#   tools/board-test/run.sh BUILD_DIR PACKAGE_DIR
# FS_SUITE picks the suite (kernel.env): bookworm (default) takes its packages and arm64
# libraries from this machine; trixie from FS_BOARD_ROOT, a trixie root with arm64 multiarch
# (tools/dev's cross root), where the downloads and the module build run too (its kbuild
# programs need trixie's libc). Downloads and builds are cached in build/board-test/
# (build/board-test-trixie/); a rerun only repacks the initramfs and boots (seconds). Exits
# non-zero when any check fails.
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
repo=$(cd "$here/../.." && pwd)
build=${1:?build dir (build/rpi4-release)}
packages=${2:?package dir (build/packages)}
# shellcheck source=kernel.env
. "$here/kernel.env"
abi=$FS_KERNEL_ABI
kver=$FS_KERNEL_VERSION
series=$FS_KERNEL_SERIES
kbuild=$FS_KERNEL_KBUILD
release=$abi-arm64
suite=${FS_SUITE:-bookworm}
out=$repo/build/board-test
[ "$suite" = bookworm ] || out=$repo/build/board-test-$suite
debs=$out/debs
x=$out/x                        # extracted kernel, headers, kbuild, busybox, IPA
kmod=$out/kmod-$release         # gpio-sim, irq_sim, vimc built out of tree
root=$out/root                  # the guest's root file system (rebuilt every run)
mkdir -p "$debs" "$x"
t_start=$(date +%s.%N)
step() { echo "board-test: $*"; }

# Where apt, the arm64 libraries and the module build come from: this machine (/), or the
# suite's root with $out bind-mounted at /board-test, so in_root sees $x as $bx.
lib_root=${FS_BOARD_ROOT:-}
bx=$x
in_root() { "$@"; }
if [ "$suite" != bookworm ]; then
  [ -n "$lib_root" ] && [ -f "$lib_root/etc/debian_version" ] ||
    { echo "board-test: FS_SUITE=$suite needs FS_BOARD_ROOT, a $suite root (sudo FS_SUITE=$suite tools/dev board-test)" >&2; exit 2; }
  lib_root=$(cd "$lib_root" && pwd)
  mkdir -p "$lib_root/board-test"
  mount --bind "$out" "$lib_root/board-test"
  trap 'umount "$lib_root/board-test"' EXIT
  bx=/board-test/x
  in_root() { chroot "$lib_root" "$@"; }
fi

# --- 1. Debian packages (pinned), downloaded once ------------------------------------------------
fetch=()
want=("linux-image-$release:arm64=$kver" "linux-headers-$release:arm64=$kver"
      "linux-headers-$abi-common=$kver" "$kbuild:amd64=$kver" "linux-source-$series=$kver"
      "busybox-static:arm64" "libcamera-ipa:arm64")
for p in "${want[@]}"; do
  name=${p%%[:=]*}
  ls "$debs/${name}_"*.deb >/dev/null 2>&1 || fetch+=("$p")
done
if [ ${#fetch[@]} -gt 0 ]; then
  step "downloading ${fetch[*]}"
  in_root sh -c 'cd "$0" && apt-get download -q "$@"' "${bx%/x}/debs" "${fetch[@]}" 2>&1 |
    grep -v "unsandboxed" || true
  for p in "${fetch[@]}"; do
    name=${p%%[:=]*}
    ls "$debs/${name}_"*.deb >/dev/null 2>&1 || {
      echo "board-test: cannot download $p (pinned in tools/board-test/kernel.env: is it still" \
           "in the archive? apt-cache madison ${p%%=*})" >&2
      exit 1
    }
  done
fi

# --- 2. Extracted (dpkg-deb -x, nothing installed), once -----------------------------------------
if [ ! -f "$x/.done-$kver" ]; then
  step "extracting the kernel, headers, kbuild, busybox and libcamera IPA"
  rm -rf "$x" && mkdir -p "$x"
  for d in "$debs"/linux-image-"$release"_*.deb "$debs"/linux-headers-*.deb \
           "$debs"/"$kbuild"_*.deb "$debs"/busybox-static_*.deb "$debs"/libcamera-ipa_*.deb; do
    dpkg-deb -x "$d" "$x"
  done
  # The arm64 headers include the common Makefile by its installed path: point it here.
  sed -i "s#include /usr/src/linux-headers-$abi-common/Makefile#include $bx/usr/src/linux-headers-$abi-common/Makefile#" \
    "$x/usr/src/linux-headers-$release/Makefile"
  touch "$x/.done-$kver"
fi

# --- 3. gpio-sim, irq_sim and vimc, built out of tree against those headers, once ----------------
if [ ! -f "$kmod/vimc.ko" ] || [ ! -f "$kmod/gpio-sim.ko" ] || [ ! -f "$kmod/irq_sim.ko" ]; then
  step "building gpio-sim, irq_sim and vimc for $release (out of tree)"
  src=$out/src
  mkdir -p "$src" "$kmod"
  source_name=linux-source-$series
  tarball=$src/usr/src/$source_name.tar.xz
  [ -f "$tarball" ] || dpkg-deb --fsys-tarfile "$debs"/"$source_name"_*.deb |
    tar -x -C "$src" ./usr/src/"$source_name".tar.xz
  tar -xJf "$tarball" -C "$src" --wildcards "$source_name"/drivers/gpio/gpio-sim.c \
    "$source_name"/drivers/gpio/gpiolib.h "$source_name"/kernel/irq/irq_sim.c \
    "$source_name/drivers/media/test-drivers/vimc/*"
  s=$src/$source_name
  cp "$s"/drivers/gpio/gpio-sim.c "$s"/drivers/gpio/gpiolib.h "$s"/kernel/irq/irq_sim.c \
     "$s"/drivers/media/test-drivers/vimc/*.[ch] "$kmod"/
  # Debian's kernel has no CONFIG_IRQ_SIM: build it as a module. irq_to_desc() is not exported
  # to modules; generic_handle_irq() does the same for a simulated interrupt.
  sed -i 's/handle_simple_irq(irq_to_desc(irqnum));/generic_handle_irq(irqnum);/' "$kmod/irq_sim.c"
  grep -q 'generic_handle_irq(irqnum)' "$kmod/irq_sim.c"
  sed -i '0,/^#include/s//#include <linux\/module.h>\n#include/' "$kmod/irq_sim.c"
  printf '\nMODULE_LICENSE("GPL");\nMODULE_DESCRIPTION("interrupt simulator, out of tree for gpio-sim");\n' \
    >> "$kmod/irq_sim.c"
  cp "$here/Kbuild" "$kmod/Kbuild"
  in_root make -s -C "$bx/usr/src/linux-headers-$release" M="${bx%/x}/${kmod##*/}" ARCH=arm64 \
    CROSS_COMPILE=aarch64-linux-gnu- -j2 modules 2>&1 | grep -v "Skipping BTF" || true
  for m in irq_sim gpio-sim vimc; do
    [ -f "$kmod/$m.ko" ] || { echo "board-test: building $m.ko failed" >&2; exit 1; }
  done
  rm -rf "$src/$source_name"
fi

# --- 4. The guest's root file system, every run ---------------------------------------------------
step "assembling the initramfs"
rm -rf "$root"
mkdir -p "$root"/{bin,sbin,usr/bin,usr/sbin,usr/lib/aarch64-linux-gnu,usr/local/bin,usr/local/lib,etc,lib/modules/extra}
ln -s usr/lib "$root/lib64"
busybox=$x/bin/busybox
[ -f "$busybox" ] || busybox=$x/usr/bin/busybox  # trixie's package ships it in /usr/bin
cp "$busybox" "$root/bin/busybox" && ln -s busybox "$root/bin/sh"
# The packages as a deployer installs them (contents only: no dpkg in the guest).
for d in "$packages"/fingersight_*_arm64.deb "$packages"/fingersight-libcamera_*_arm64.deb; do
  [ -f "$d" ] || { echo "board-test: missing $d (tools/dev package)" >&2; exit 1; }
  dpkg-deb -x "$d" "$root"
done
cp -a "$x/usr/lib/aarch64-linux-gnu/libcamera" "$root/usr/lib/aarch64-linux-gnu/"
mkdir -p "$root/usr/share" && cp -a "$x/usr/share/libcamera" "$root/usr/share/"
# libcamera 0.4 (trixie) keeps its IPA proxies in libexec; 0.0.3 (bookworm) beside the modules.
if [ -d "$x/usr/libexec/aarch64-linux-gnu/libcamera" ]; then
  mkdir -p "$root/usr/libexec/aarch64-linux-gnu"
  cp -a "$x/usr/libexec/aarch64-linux-gnu/libcamera" "$root/usr/libexec/aarch64-linux-gnu/"
fi
aarch64-linux-gnu-gcc -O2 -static -Wall -Wextra -o "$root/usr/local/bin/gpiosim_watch" \
  "$here/guest/gpiosim_watch.c"
aarch64-linux-gnu-gcc -O2 -shared -fPIC -Wall -Wextra -o "$root/usr/local/lib/udev_null.so" \
  "$here/guest/udev_null.c"
cp "$here/guest/init" "$root/init"

# Shared libraries: what the arm64 loader resolves for each program, from the suite's arm64
# multiarch packages (the same versions a Pi OS board of that release has): this machine's
# (bookworm) or the suite's root (-L: the loader's paths are the root's).
libs_of() {
  qemu-aarch64-static -L "${lib_root:-/}" /usr/lib/aarch64-linux-gnu/ld-linux-aarch64.so.1 --list "$1" |
    awk '/=> \// { print $3 } /^\t\/[^ ]+ \(/ { print $1 }'
}
for f in "$root/usr/bin/fingersight" "$root/usr/lib/fingersight/fs_camera_libcamera.so" \
         "$root"/usr/lib/aarch64-linux-gnu/libcamera/ipa_*.so \
         "$root"/usr/lib/aarch64-linux-gnu/libcamera/*_ipa_proxy \
         "$root"/usr/libexec/aarch64-linux-gnu/libcamera/*_ipa_proxy; do
  [ ! -e "$f" ] || libs_of "$f"
done | sort -u | while read -r lib; do
  dest=$root/usr/lib/aarch64-linux-gnu/$(basename "$lib")
  [ -e "$dest" ] || cp -L "$lib_root$lib" "$dest"
done
mkdir -p "$root/usr/lib" && ln -sf aarch64-linux-gnu/ld-linux-aarch64.so.1 "$root/usr/lib/ld-linux-aarch64.so.1"
# /lib -> usr/lib as on Debian 12 (merged /usr): the loader's path is /lib/ld-linux-aarch64.so.1.
mv "$root/lib/modules" "$root/usr/lib/modules" && rmdir "$root/lib" && ln -s usr/lib "$root/lib"

# Kernel modules: vivid, configfs and what they need (from .modinfo "depends="), then ours.
# trixie's are xz-compressed (CONFIG_MODULE_COMPRESS_XZ) under /usr/lib/modules: each one taken
# is unpacked first, so busybox's insmod and objcopy see a plain .ko.
moddir=$x/lib/modules/$release/kernel
[ -d "$moddir" ] || moddir=$x/usr/lib/modules/$release/kernel
unxz_dir=$out/modules-unxz
rm -rf "$unxz_dir" && mkdir -p "$unxz_dir"
declare -A path_of=() seen=()
while read -r f; do
  n=${f##*/}; n=${n%.xz}; n=${n%.ko}; path_of[${n//-/_}]=$f
done < <(find "$moddir" -name '*.ko' -o -name '*.ko.xz')
for m in irq_sim gpio-sim vimc; do path_of[${m//-/_}]=$kmod/$m.ko; done
order=()
add_module() {  # depth first: dependencies before the module
  local n=${1//-/_}
  [ -n "${seen[$n]:-}" ] && return 0
  seen[$n]=1
  local f=${path_of[$n]:-}
  [ -n "$f" ] || { echo "board-test: module $1 not found" >&2; exit 1; }
  if [ "${f%.xz}" != "$f" ]; then
    local plain=$unxz_dir/$(basename "${f%.xz}")
    xz -dc "$f" > "$plain"
    f=$plain
  fi
  local deps
  deps=$(aarch64-linux-gnu-objcopy -O binary -j .modinfo "$f" /dev/stdout | tr '\0' '\n' |
         sed -n 's/^depends=//p' | tr ',' ' ')
  for d in $deps; do add_module "$d"; done
  order+=("$f")
}
for m in configfs vivid irq_sim gpio-sim vimc; do add_module $m; done
: > "$root/lib/modules/extra/order"
for f in "${order[@]}"; do
  cp "$f" "$root/lib/modules/extra/"
  basename "$f" >> "$root/lib/modules/extra/order"
done

initrd=$out/initrd.cpio.gz
(cd "$root" && find . | cpio -o -H newc --quiet | gzip -1) > "$initrd"
step "initramfs $(du -h "$initrd" | cut -f1), modules: $(tr '\n' ' ' < "$root/lib/modules/extra/order")"

# --- 5. Boot and test ---------------------------------------------------------------------------
log=$out/guest.log
step "booting $release under qemu-system-aarch64 (log: $log)"
t_boot=$(date +%s.%N)
set +e
timeout 600 qemu-system-aarch64 -M virt -cpu cortex-a72 -smp 2 -m 1024 -nographic -no-reboot -nic none \
  -kernel "$x/boot/vmlinuz-$release" -initrd "$initrd" \
  -append "console=ttyAMA0 rdinit=/init quiet loglevel=3 panic=-1" > "$log" 2>&1
qemu_rc=$?
set -e
t_end=$(date +%s.%N)
tr -d '\r' < "$log" | grep -v '^RESULT ' | sed -n '/board-test: kernel/,/BOARD-TEST-END/p' | sed 's/^/  | /'

echo
printf '%-32s %-6s %s\n' CHECK RESULT DETAIL
tr -d '\r' < "$log" | sed -n 's/^RESULT \(PASS\|FAIL\|SKIP\) \([^:]*\): \(.*\)$/\2|\1|\3/p' |
  while IFS='|' read -r name st detail; do printf '%-32s %-6s %s\n' "$name" "$st" "$detail"; done
pass=$(tr -d '\r' < "$log" | grep -c '^RESULT PASS' || true)
fail=$(tr -d '\r' < "$log" | grep -c '^RESULT FAIL' || true)
skip=$(tr -d '\r' < "$log" | grep -c '^RESULT SKIP' || true)
ended=$(tr -d '\r' < "$log" | grep -c '^BOARD-TEST-END' || true)
printf 'board-test: boot and test %.1f s, total %.1f s\n' "$(awk "BEGIN{print $t_end - $t_boot}")" \
  "$(awk "BEGIN{print $t_end - $t_start}")"
if [ "$ended" = 0 ]; then
  echo "board-test: the guest did not finish (qemu exit $qemu_rc); see $log" >&2
  fail=$((fail + 1))
fi
# The closing line alone, as test runners print it.
echo "board-test: $pass passed, $fail failed, $skip skipped"
[ "$fail" = 0 ] && [ "$pass" -gt 0 ]
