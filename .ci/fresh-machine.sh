#!/usr/bin/env bash
# Fresh-machine check: does a new user on Debian 12 get a working BMD Studio
# from the README alone?
#
#   .ci/fresh-machine.sh [COMMIT]      (default HEAD; needs root and debootstrap)
#
# 1. Builds a minimal Debian 12 root (debootstrap --variant=minbase bookworm)
#    from the apt source this machine is configured with, and keeps an
#    untouched copy of it.
# 2. Clones COMMIT into the root and runs the README's two Quick-start commands
#    verbatim, except that the first one's viewer is started under xvfb-run with
#    --screenshot so that it exits (the X server is the check's own install).
# 3. Installs into a prefix there and builds .ci/consumer against it; builds
#    the .deb packages (cpack -G DEB), installs bmd-studio's with
#    `apt-get install ./...deb` into the untouched copy and runs `bmd --version`,
#    `bmd denoise` and `bmd-studio --screenshot` there; then installs
#    libbmd-dev's with a compiler and builds .ci/consumer against it.
#
# Each step prints its wall time; the script stops at the first failure with
# its status. Roots live under $BMD_FRESH_DIR (default /var/tmp) and are
# removed afterwards unless BMD_FRESH_KEEP=1. Mounts (proc, sys, dev) are made
# in a private mount namespace per command, so nothing stays mounted.
set -uo pipefail
here=$(cd "$(dirname "$0")/.." && pwd) || exit 1
# shellcheck source=steps.sh
source "$here/.ci/steps.sh"

if [[ $(id -u) -ne 0 ]]; then
  echo "fresh-machine.sh: needs root (debootstrap, chroot)" >&2
  exit 1
fi
if ! command -v debootstrap >/dev/null; then
  echo "fresh-machine.sh: needs debootstrap (apt-get install debootstrap)" >&2
  exit 1
fi
commit=$(git -C "$here" rev-parse --verify "${1:-HEAD}^{commit}") || {
  echo "fresh-machine.sh: '${1:-HEAD}' is not a commit of $here" >&2
  exit 1
}

# The host's Debian mirror and security mirror for bookworm (deb822 or
# one-line sources), so the root uses the same source as this machine.
host_uri() {  # host_uri SUITE
  local suite=$1 f
  for f in /etc/apt/sources.list /etc/apt/sources.list.d/*.list /etc/apt/sources.list.d/*.sources; do
    [[ -f $f ]] || continue
    if [[ $f == *.sources ]]; then
      awk -v s="$suite" '
        /^[ \t]*$/ { if (uri != "" && ok) { print uri; exit } uri = ""; ok = 0; next }
        /^URIs:/ { uri = $2 }
        /^Suites:/ { for (i = 2; i <= NF; ++i) if ($i == s) ok = 1 }
        END { if (uri != "" && ok) print uri }' "$f"
    else
      awk -v s="$suite" '$1 == "deb" {
        i = 2; if ($i ~ /^\[/) { while ($i !~ /\]$/) ++i; ++i }
        if ($(i + 1) == s) print $i }' "$f"
    fi
  done | head -n1
}
mirror=$(host_uri bookworm)
security=$(host_uri bookworm-security)
if [[ -z $mirror ]]; then
  echo "fresh-machine.sh: no bookworm source in /etc/apt/sources.list*" >&2
  exit 1
fi

work=$(mktemp -d "${BMD_FRESH_DIR:-/var/tmp}/bmd-fresh.XXXXXX")
cleanup() {
  if [[ ${BMD_FRESH_KEEP:-0} == 1 ]]; then
    echo "fresh-machine.sh: roots kept in $work" >&2
  else
    rm -rf --one-file-system "$work"
  fi
}
trap cleanup EXIT
base=$work/base     # pristine minbase root, never entered
build=$work/build   # the README's commands run here
pkg=$work/pkg       # the .deb is installed here
echo "fresh-machine.sh: commit $commit, mirror $mirror, work $work" >&2

# in_root ROOT COMMAND...: COMMAND inside ROOT as root with a clean
# environment; proc, sys and dev are mounted in a private mount namespace that
# ends with the command. IN_ROOT_OFFLINE=1 adds an empty network namespace.
in_root() {
  local root=$1 net=()
  shift
  if [[ ${IN_ROOT_OFFLINE:-0} == 1 ]]; then net=(--net); fi
  unshare --mount --propagation private "${net[@]}" -- /bin/bash -c '
    r=$1; shift
    mount -t proc proc "$r/proc" && mount -t sysfs sysfs "$r/sys" && mount --rbind /dev "$r/dev" || exit 1
    exec chroot "$r" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb \
      PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin "$@"' _ "$root" "$@"
}

make_base() {
  debootstrap --variant=minbase bookworm "$base" "$mirror" >"$work/debootstrap.log" 2>&1 || {
    tail -n 20 "$work/debootstrap.log" >&2
    return 1
  }
  # Every command's status is checked: a failed copy must fail the step, not
  # only the last command of the function.
  {
    echo "deb $mirror bookworm main"
    echo "deb $mirror bookworm-updates main"
    if [[ -n $security ]]; then echo "deb $security bookworm-security main"; fi
  } >"$base/etc/apt/sources.list" || return 1
  # The host's Acquire settings (e.g. a frozen mirror's Check-Valid-Until).
  local f
  for f in /etc/apt/apt.conf.d/*; do
    if grep -q '^Acquire::' "$f" 2>/dev/null; then cp "$f" "$base/etc/apt/apt.conf.d/" || return 1; fi
  done
  cp -L /etc/resolv.conf "$base/etc/resolv.conf" || return 1
}

# The two Quick-start commands; the first one ends by starting the viewer.
cmd_view=$(cd "$here" && readme_command "&& build/app/viewer/bmd-studio") || exit 1
cmd_test=$(cd "$here" && readme_command "ctest --test-dir build") || exit 1
view_tail=" && build/app/viewer/bmd-studio"
if [[ $cmd_view != *"$view_tail" ]]; then
  echo "fresh-machine.sh: the README's viewer command no longer ends with '$view_tail'" >&2
  exit 1
fi
cmd_view_build=${cmd_view%"$view_tail"}
xvfb='xvfb-run -a -s "-screen 0 1600x900x24"'
src=/src/bmd-studio

# expect_failure ROOT RC TEXT COMMAND: COMMAND in ROOT must exit RC and print
# TEXT, and must leave build-essential uninstalled (nothing half-installed).
expect_failure() {
  local root=$1 want_rc=$2 text=$3 out rc=0
  shift 3
  out=$(in_root "$root" "$@" 2>&1) || rc=$?
  printf '%s\n' "$out" | sed 's/^/  | /' >&2
  if [[ $rc -ne $want_rc ]] || ! grep -qF -- "$text" <<<"$out"; then
    echo "fresh-machine.sh: expected exit $want_rc and '$text', got exit $rc" >&2
    return 1
  fi
  if in_root "$root" dpkg-query -W -f='${Status}' build-essential 2>/dev/null | grep -q "install ok installed"; then
    echo "fresh-machine.sh: build-essential got installed anyway" >&2
    return 1
  fi
}

png_ok() {  # png_ok FILE: exists and is a PNG
  [[ -s $1 ]] && [[ $(head -c 8 "$1" | od -An -tx1 | tr -d ' \n') == 89504e470d0a1a0a ]] || {
    echo "fresh-machine.sh: $1 is missing or not a PNG" >&2
    return 1
  }
}

t_all=$SECONDS
step "debootstrap minbase bookworm" make_base
step "copy the untouched root" cp -a "$base" "$pkg"
step "copy the untouched root (build)" cp -a "$base" "$build"
step "clone $commit" bash -c "git clone -q --no-local '$here' '$build$src' && git -C '$build$src' checkout -q --detach '$commit'"
step "install-deps.sh as a user without sudo says what to run" expect_failure "$build" 1 \
  "As root, run:" runuser -u nobody -- bash -c "cd $src && third_party/install-deps.sh"
IN_ROOT_OFFLINE=1 step "install-deps.sh without network fails and says so" expect_failure "$build" 1 \
  "apt could not reach its sources" bash -c "cd $src && third_party/install-deps.sh"
step "README command 1 without its viewer: $cmd_view_build" in_root "$build" bash -c "cd $src && $cmd_view_build"
step "X server for the viewer (the check's own)" in_root "$build" apt-get install -y -qq --no-install-recommends xvfb xauth
step "README command 1's viewer, with --screenshot" in_root "$build" bash -c "cd $src && $xvfb build/app/viewer/bmd-studio --screenshot /tmp/fresh-viewer.png"
step "the viewer wrote a PNG" png_ok "$build/tmp/fresh-viewer.png"
step "README command 2: $cmd_test" in_root "$build" bash -c "cd $src && $cmd_test"
step "cmake --install into a prefix" in_root "$build" cmake --install "$src/build" --prefix /tmp/prefix
step "the internal headers are not installed" in_root "$build" bash -c "! test -e /tmp/prefix/include/bmd/parallel.h"
step "consumer project against the prefix" in_root "$build" bash -c \
  "cmake -S $src/.ci/consumer -B /tmp/consumer-prefix -DCMAKE_PREFIX_PATH=/tmp/prefix && cmake --build /tmp/consumer-prefix && /tmp/consumer-prefix/consumer $src/assets/fandisk-noisy.obj"
step "the prefix's bmd runs" in_root "$build" /tmp/prefix/bin/bmd --version
step "cpack -G DEB" in_root "$build" bash -c "cd $src/build && cpack -G DEB"
step "copy the packages" bash -c "cp '$build$src'/build/*.deb '$pkg/tmp/'"
step "apt-get install ./bmd-studio_*.deb" in_root "$pkg" bash -c \
  "apt-get update -qq && DEBIAN_FRONTEND=noninteractive apt-get install -y -qq /tmp/bmd-studio_*.deb"
step "bmd --version" in_root "$pkg" bmd --version
step "bmd denoise (installed mesh)" in_root "$pkg" bash -c \
  "bmd denoise /usr/share/bmd-studio/fandisk-noisy.obj -o /tmp/out.ply --iterations 2 && test -s /tmp/out.ply"
step "X server (the check's own)" in_root "$pkg" apt-get install -y -qq --no-install-recommends xvfb xauth
step "bmd-studio --screenshot (installed)" in_root "$pkg" bash -c "cd /tmp && $xvfb bmd-studio --screenshot /tmp/pkg-viewer.png"
step "the installed viewer wrote a PNG" png_ok "$pkg/tmp/pkg-viewer.png"
step "apt-get install ./libbmd-dev_*.deb with a compiler" in_root "$pkg" bash -c \
  "DEBIAN_FRONTEND=noninteractive apt-get install -y -qq --no-install-recommends /tmp/libbmd-dev_*.deb g++ cmake make"
step "copy the consumer project" cp -r "$here/.ci/consumer" "$pkg/tmp/consumer"
step "consumer links bmd::core from /usr" in_root "$pkg" bash -c \
  "cmake -S /tmp/consumer -B /tmp/consumer-build && cmake --build /tmp/consumer-build && /tmp/consumer-build/consumer /usr/share/bmd-studio/fandisk-noisy.obj"
mkdir -p "$here/build-fresh"
cp "$build/tmp/fresh-viewer.png" "$pkg/tmp/pkg-viewer.png" "$here/build-fresh/" 2>/dev/null || true
step_summary
echo "fresh-machine.sh: passed in $((SECONDS - t_all)) s (screenshots in build-fresh/)" >&2
