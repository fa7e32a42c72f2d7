#!/usr/bin/env bash
# Boots Debian's kernel under qemu-system-x86_64 (TCG) with a busybox initramfs holding can-utils, kernel modules
# and our statically linked VM test binaries, runs every case script and reports through the serial console.
#
#   run_vm.sh --work DIR --cases DIR --modules FILE [--bin FILE]... [--file SRC=DEST]... [--timeout S]
#
# --work     cache + scratch folder (under the build tree): the kernel packages are downloaded once into
#            DIR/kernel-cache with `apt-get download` (the linux-image-amd64 metapackage is resolved at run time,
#            because Debian replaces kernel versions on its mirrors).
# --cases    folder of *.sh case scripts, run in name order inside the VM with /bin/sh (busybox); a case passes
#            when it exits 0. Other files in the folder (expected outputs) are copied next to them (/cases).
# --modules  text file: one kernel module per line, optional parameters after the name ("i2c-stub chip_addr=0x40");
#            loaded in order with insmod; '#' starts a comment.
# --bin      a (static) executable copied to /bin in the VM; repeatable.
# --file     a data file copied to /DEST in the VM (e.g. firmware/config/bluerov2_heavy.toml, which a scenario in
#            /cases finds by walking up from /cases); repeatable.
# Exit: 0 all cases passed, 1 a case failed or the VM did not report, 77 qemu is not installed (ctest SKIP).
set -euo pipefail

work="" cases="" modules="" timeout_s=90
bins=()
files=()
while (($#)); do
  case "$1" in
    --work) work=$2; shift 2 ;;
    --cases) cases=$2; shift 2 ;;
    --modules) modules=$2; shift 2 ;;
    --bin) bins+=("$2"); shift 2 ;;
    --file) files+=("$2"); shift 2 ;;
    --timeout) timeout_s=$2; shift 2 ;;
    *) echo "run_vm.sh: unknown argument '$1'" >&2; exit 2 ;;
  esac
done
[[ -n $work && -d $cases && -f $modules ]] || { echo "run_vm.sh: need --work, --cases DIR, --modules FILE" >&2; exit 2; }

if ! command -v qemu-system-x86_64 >/dev/null; then
  echo "SKIP: qemu-system-x86_64 not installed (apt-get install qemu-system-x86); the SocketCAN VM test needs it"
  exit 77
fi
need=(busybox cpio candump cansend ip apt-get dpkg-deb)
for t in "${need[@]}"; do
  command -v "$t" >/dev/null || { echo "FAIL: '$t' not found (install busybox-static cpio can-utils iproute2; .ci/deps.sh does)"; exit 1; }
done
file_is_static() { ! ldd "$1" >/dev/null 2>&1; }
bb=$(command -v busybox)
file_is_static "$bb" || { echo "FAIL: $bb is dynamically linked; install busybox-static"; exit 1; }

t0=$(date +%s.%N)
mkdir -p "$work/kernel-cache"
kc=$(cd "$work/kernel-cache" && pwd)

# ---- kernel: metapackage → versioned image package, downloaded once ----
if [[ ! -f $kc/ready ]]; then
  echo "== downloading Debian's kernel (linux-image-amd64) into $kc"
  rm -rf "$kc"/* && cd "$kc"
  apt-get download linux-image-amd64 2>&1 | grep -v '^W: Download is performed unsandboxed' || true
  meta=$(ls linux-image-amd64_*.deb 2>/dev/null | head -1)
  [[ -n $meta ]] || { echo "FAIL: apt-get download linux-image-amd64 failed (no network/apt sources?)"; exit 1; }
  dep=$(dpkg-deb -f "$meta" Depends | tr ',' '\n' | sed -n 's/^ *\(linux-image-[^ ]*\).*/\1/p' | head -1)
  [[ -n $dep ]] || { echo "FAIL: cannot resolve the kernel package from $meta"; exit 1; }
  apt-get download "$dep" 2>&1 | grep -v '^W: Download is performed unsandboxed' || true
  img=$(ls "${dep}"_*.deb 2>/dev/null | head -1)
  [[ -n $img ]] || { echo "FAIL: apt-get download $dep failed"; exit 1; }
  dpkg-deb -x "$img" root
  touch ready
  cd - >/dev/null
fi
vmlinuz=$(ls "$kc"/root/boot/vmlinuz-* | head -1)
kver=${vmlinuz##*/vmlinuz-}
moddir="$kc/root/lib/modules/$kver"
echo "== kernel $kver"

# ---- initramfs ----
ir="$work/initramfs"
rm -rf "$ir"
mkdir -p "$ir"/{bin,sbin,lib,lib64,proc,sys,dev,tmp,modules,cases,usr/bin,usr/sbin}
cp "$bb" "$ir/bin/busybox"
copy_with_libs() {  # binary → /bin plus its shared libraries at their own paths
  local b=$1
  # Without debug info: a -g build's static executables (rov-sim 142 MB) overflow the VM's 512 MB as an
  # unpacked initramfs ("Initramfs unpacking failed: write error"). The symbols stay for backtraces.
  strip --strip-debug -o "$ir/bin/${b##*/}" "$b"
  if ! file_is_static "$b"; then
    ldd "$b" | grep -o '/[^ ]*' | while read -r lib; do
      mkdir -p "$ir$(dirname "$lib")"
      cp -L "$lib" "$ir$lib"
    done
  fi
}
for t in candump cansend ip; do copy_with_libs "$(command -v $t)"; done
for b in "${bins[@]}"; do copy_with_libs "$b"; done
cp "$cases"/* "$ir/cases/"
for f in "${files[@]}"; do
  src=${f%%=*} dst=${f#*=}
  [[ -f $src && -n $dst && $dst != "$f" ]] || { echo "FAIL: --file '$f': need an existing SRC=DEST"; exit 1; }
  mkdir -p "$ir/$(dirname "$dst")"
  cp "$src" "$ir/$dst"
done

: > "$ir/modules/load.list"
while read -r name params; do
  [[ -z $name || $name == \#* ]] && continue
  ko=$(find "$moddir" -name "$name.ko" -o -name "$name.ko.xz" -o -name "$name.ko.zst" | head -1)
  [[ -n $ko ]] || { echo "FAIL: module $name not found under $moddir"; exit 1; }
  case "$ko" in
    *.xz) xz -dc "$ko" > "$ir/modules/$name.ko" ;;
    *.zst) zstd -qdc "$ko" > "$ir/modules/$name.ko" ;;
    *) cp "$ko" "$ir/modules/$name.ko" ;;
  esac
  echo "$name ${params:-}" >> "$ir/modules/load.list"
done < "$modules"

cat > "$ir/init" <<'INIT'
#!/bin/busybox sh
/bin/busybox --install -s /bin
export PATH=/bin:/sbin:/usr/bin:/usr/sbin
mount -t proc proc /proc; mount -t sysfs sys /sys; mount -t devtmpfs dev /dev 2>/dev/null; mount -t tmpfs tmp /tmp
echo "ROVVM-BOOTED $(uname -r)"
fails=0
while read -r name params; do
  if ! insmod /modules/$name.ko $params; then echo "ROVVM-MODULE-FAIL $name"; fails=$((fails+1)); fi
done < /modules/load.list
ip link add dev vcan0 type vcan && ip link set up vcan0 || { echo "ROVVM-VCAN-FAIL"; fails=$((fails+1)); }
for c in /cases/*.sh; do
  n=${c##*/}
  echo "ROVVM-CASE-START $n"
  (cd /cases && sh "$c") 2>&1
  rc=$?
  echo "ROVVM-CASE-END $n rc=$rc"
  [ $rc -eq 0 ] || fails=$((fails+1))
done
echo "ROVVM-DONE fails=$fails"
poweroff -f
INIT
chmod +x "$ir/init"
(cd "$ir" && find . | cpio -o -H newc --quiet | gzip -1) > "$work/initrd.gz"
t1=$(date +%s.%N)

# ---- boot ----
log="$work/console.log"
echo "== booting qemu (TCG, timeout ${timeout_s}s), console log: $log"
set +e
timeout --kill-after=5 "$timeout_s" qemu-system-x86_64 -machine q35 -accel tcg -m 512 -smp 1 -nographic \
  -no-reboot -kernel "$vmlinuz" -initrd "$work/initrd.gz" \
  -append "console=ttyS0 panic=-1 quiet loglevel=3 rdinit=/init" </dev/null > "$log" 2>&1
qrc=$?
set -e
t2=$(date +%s.%N)
grep -v '^\s*$' "$log" | grep -v 'ROVVM-CASE-START' | tail -n 200 | sed 's/\r$//'
awk -v a="$t0" -v b="$t1" -v c="$t2" 'BEGIN { printf "== timing: prepare %.1fs, VM %.1fs\n", b - a, c - b }'
if ((qrc == 124 || qrc == 137)); then echo "FAIL: VM hit the ${timeout_s}s timeout"; exit 1; fi
grep -q "ROVVM-DONE fails=0" "$log" || { echo "FAIL: VM cases failed or the VM did not report (qemu rc=$qrc)"; exit 1; }
ncases=$(grep -c "ROVVM-CASE-END" "$log")
echo "== VM: all $ncases case(s) passed"
