# Sourced by .ci/mission and .ci/test: install the Debian packages rovctl needs when they are missing.
# Usage: rov_install_deps pkg...   (core packages are always included)
rov_install_deps() {
  local core=(build-essential cmake pkg-config libeigen3-dev libgtest-dev libgmock-dev googletest libbenchmark-dev
              libtomlplusplus-dev libcli11-dev python3-numpy python3-matplotlib
              # matplotlib's fonttools takes python3-scipy or python3-munkres: the small one spares scipy and
              # what it pulls in (pythran, the Boost headers: 210 MB unpacked; 49 → 38 s of install here)
              python3-munkres
              qemu-system-x86 busybox-static can-utils cpio xz-utils zstd iproute2  # VM SocketCAN test (tests/vm)
              g++-aarch64-linux-gnu g++-arm-linux-gnueabihf qemu-user valgrind  # cross builds, callgrind
              ninja-build nodejs)  # ninja: CI's builds; node: cli.mavlink_e2e: node-mavlink as an independent ground station (tests/cli)
  local want=("${core[@]}" "$@") missing=()
  for p in "${want[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if ((${#missing[@]})); then
    echo "== installing missing Debian packages: ${missing[*]}"
    local sudo=""
    [ "$(id -u)" -eq 0 ] || sudo=sudo
    $sudo apt-get update -qq || true
    DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
  fi
  # Debian's nodejs comes without npm (package npm); NodeSource's nodejs carries npm and conflicts with it.
  if command -v node >/dev/null && ! command -v npm >/dev/null; then
    echo "== installing npm (nodejs without it)"
    local sudo2=""
    [ "$(id -u)" -eq 0 ] || sudo2=sudo
    $sudo2 apt-get update -qq || true
    DEBIAN_FRONTEND=noninteractive $sudo2 apt-get install -y -qq --no-install-recommends npm
  fi
}
