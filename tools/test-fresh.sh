#!/bin/bash
# `make test-fresh`: run `make test` on a bare Debian 12 root, as a new user's machine would.
#
# Bootstraps Debian 12 (mmdebstrap --variant=apt: Debian's essential packages and apt, plus the
# make and git a user needs to get and run the workspace), copies the committed tree into it
# (git archive HEAD: uncommitted changes are not tested), gives it /proc, /dev, /dev/pts,
# /dev/shm, /etc/hosts (localhost) and /etc/resolv.conf, and runs `make test` inside with
# chroot. So a package that this machine has but tools/install-deps.sh does not install fails
# here. Whatever happens, everything mounted is unmounted and the root is removed (KEEP=1
# keeps it for a look, unmounted). Needs root (mount, chroot) and the network to Debian's mirror.
#   FRESH_ROOT=/path   where to build the root (default: a new directory under /tmp)
#   FRESH_TARGET=...   the make targets to run inside (default: test test-hosts: the distributed
#                      mode across network namespaces, which mounts under the root's /run/netns)
set -euo pipefail
cd "$(dirname "$0")/.."
if [ "$(id -u)" != 0 ]; then
  echo "test-fresh: needs root (mmdebstrap, mount, chroot); run it as root or with sudo" >&2
  exit 2
fi
git rev-parse --verify -q HEAD >/dev/null || { echo "test-fresh: no commit to test" >&2; exit 2; }
if ! command -v mmdebstrap >/dev/null; then
  echo "test-fresh: installing mmdebstrap (on this machine, not in the root)"
  apt-get -o DPkg::Lock::Timeout=600 update -q
  DEBIAN_FRONTEND=noninteractive apt-get -o DPkg::Lock::Timeout=600 install -y -q \
    --no-install-recommends mmdebstrap
fi

ROOT=${FRESH_ROOT:-$(mktemp -d /tmp/test-fresh.XXXXXX)}
TARGET=${FRESH_TARGET:-test test-hosts}
MOUNTS=()
cleanup() {
  local rc=$? m i
  # first everything mounted under the root, deepest first: ours, and what the run mounted itself
  # (ip netns: /run/netns, and a namespace a killed run left)
  for m in $(awk -v r="$ROOT/" 'index($2, r) == 1 {print $2}' /proc/self/mounts | sort -r); do
    umount "$m" 2>/dev/null || umount -l "$m" || echo "test-fresh: could not unmount $m" >&2
  done
  # then the root itself (bound onto itself, so that it is a mount point for ip netns)
  for ((i = ${#MOUNTS[@]} - 1; i >= 0; i--)); do
    m=${MOUNTS[i]}
    mountpoint -q "$m" || continue
    umount "$m" 2>/dev/null || umount -l "$m" || echo "test-fresh: could not unmount $m" >&2
  done
  if grep -q " $ROOT[/ ]" /proc/self/mounts; then
    echo "test-fresh: $ROOT still has mounts; not removing it" >&2
  elif [ "${KEEP:-0}" = 1 ]; then
    echo "test-fresh: root kept at $ROOT"
  else
    rm -rf --one-file-system "$ROOT"
  fi
  exit $rc
}
trap cleanup EXIT
trap 'exit 130' INT TERM

t0=$SECONDS
echo "test-fresh: bootstrapping Debian 12 into $ROOT"
mmdebstrap --quiet --variant=apt --include=make,git bookworm "$ROOT"
echo "test-fresh: bootstrapped in $((SECONDS - t0)) s"

mkdir -p "$ROOT/root/ws"
git archive --format=tar HEAD | tar -x -C "$ROOT/root/ws"
printf '127.0.0.1\tlocalhost\n::1\tlocalhost ip6-localhost ip6-loopback\n' >"$ROOT/etc/hosts"
cp -L /etc/resolv.conf "$ROOT/etc/resolv.conf"

mnt() {  # mnt TARGET ARGS...: mount, and remember it for the cleanup
  local target=$1; shift
  mount "$@" "$target"
  MOUNTS+=("$target")
}
# the root a mount point of its own: `ip netns exec` (make test-hosts) makes / a slave mount,
# which fails on a directory that is not one ("mount --make-rslave /" failed: Invalid argument)
mnt "$ROOT" --bind "$ROOT"
mnt "$ROOT/proc" -t proc proc
mnt "$ROOT/dev" --bind /dev
mnt "$ROOT/dev/pts" --bind /dev/pts
mnt "$ROOT/dev/shm" -t tmpfs -o mode=1777 tmpfs

echo "test-fresh: make $TARGET in the bare root"
t1=$SECONDS
set +e
chroot "$ROOT" /usr/bin/env -i HOME=/root LANG=C.UTF-8 TERM=dumb CI="${CI:-}" \
  PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin \
  /bin/bash -c "cd /root/ws && make $TARGET"
rc=$?
set -e
echo "test-fresh: make $TARGET exited $rc after $((SECONDS - t1)) s (total $((SECONDS - t0)) s)"
exit $rc
