#!/usr/bin/env bash
# Proves the README's commands on a bare Debian bookworm root: builds one with
# mmdebstrap, puts a clean `git archive` of HEAD (and a copy of ../shared, when
# present) in it, and runs there, in a chroot with a clean environment:
#   1. bash scripts/setup.sh
#   2. ./build/ilnet demo --max-frames 20 --no-progress   (and checks its outputs)
#   3. bash scripts/test.sh
# Only committed work is tested (HEAD): uncommitted changes are not in the root.
#
#   scripts/check_fresh_install.sh [--no-cache] [--keep-root]
#
#   --no-cache    bootstrap a new root now, neither reading nor writing the cache
#   --keep-root   on failure, keep the root (unmounted) besides the logs
#
# Needs root (mmdebstrap --mode=root, chroot, mount) and the network. mmdebstrap
# is installed from scripts/apt-packages.txt when missing.
#
# From the host, only what a fresh machine here has and a bare root lacks goes
# in: /etc/resolv.conf and the local CA trust store (the files named by
# SSL_CERT_FILE / NODE_EXTRA_CA_CERTS, /usr/local/share/ca-certificates, an npm
# cafile). No packages, no build outputs, no models.
#
# Cache: the bootstrap tarball (a pure mmdebstrap result, never a root anything
# was installed in; each run unpacks it into a new folder) is kept in
# $ILNET_FRESH_CACHE (default /var/cache/ilnet-fresh-root), named by a hash of
# mmdebstrap's version and arguments, and bootstrapped anew when older than a
# day so security updates come in. Force a new bootstrap with --no-cache or by
# deleting that folder.
#
# Work happens in a new folder under /var/tmp, removed at the end; on failure its
# logs/ stay and their tail is printed. /proc and /dev are always unmounted
# before anything is removed, also on failure or interrupt.
set -euo pipefail
# One { } block: bash reads all of it before running, so editing this file
# during a run (it takes long) cannot change that run.
{
usage() { sed -n '2,/^set -euo/p' "$0" | sed -e '$d' -e 's/^# \{0,1\}//'; }
use_cache=1
keep_root=0
for a in "$@"; do
  case "$a" in
    --no-cache) use_cache=0 ;;
    --keep-root) keep_root=1 ;;
    -h|--help) usage; exit 0 ;;
    *) echo "check_fresh_install: unknown argument $a (see --help)" >&2; exit 2 ;;
  esac
done

die() { echo "check_fresh_install: FAILED: $*" >&2; exit 1; }
say() { echo "check_fresh_install: $*"; }

repo=$(cd "$(dirname "$0")/.." && pwd)
[ "$(id -u)" -eq 0 ] || die "must run as root (mmdebstrap --mode=root, chroot, mount)"
head=$(git -C "$repo" rev-parse --short HEAD) || die "$repo is not a git checkout"
[ -z "$(git -C "$repo" status --porcelain --untracked-files=no)" ] ||
  say "note: uncommitted changes in $repo are not tested (the root gets HEAD $head)"

command -v mmdebstrap >/dev/null || bash "$repo/scripts/install_packages.sh" mmdebstrap

suite=bookworm
debstrap_args=(--variant=apt --mode=root --format=tar "$suite")
work=$(realpath "$(mktemp -d /var/tmp/ilnet-fresh.XXXXXX)")
root="$work/root"
logs="$work/logs"
mkdir -p "$root" "$logs"
mounted=()
status=fail  # set to ok at the very end

# --- cleanup: unmount in reverse order, never delete a root with mounts in it
mounts_under_root() { awk -v r="$root" '$2 == r || index($2, r "/") == 1 { print $2 }' /proc/mounts; }
# Processes whose root is our chroot were all started by this script.
kill_root_processes() {
  local sig p pids
  for sig in TERM KILL; do
    pids=()
    for p in /proc/[0-9]*; do
      [ "$(readlink "$p/root" 2>/dev/null)" = "$root" ] && pids+=("${p#/proc/}")
    done
    ((${#pids[@]})) || return 0
    echo "check_fresh_install: stopping processes left in the root (SIG$sig): ${pids[*]}" >&2
    kill -s "$sig" "${pids[@]}" 2>/dev/null
    sleep 2
  done
}
cleanup() {
  local rc=$? i m left
  set +e
  ((${#mounted[@]})) && kill_root_processes
  for ((i = ${#mounted[@]} - 1; i >= 0; i--)); do
    m=${mounted[i]}
    umount "$m" 2>/dev/null || umount -l "$m" || echo "check_fresh_install: could not unmount $m" >&2
  done
  left=$(mounts_under_root)
  if [ -n "$left" ]; then
    echo "check_fresh_install: NOT removing $work: still mounted under it:" >&2
    echo "$left" >&2
    exit 1
  fi
  if [ "$status" = ok ]; then
    rm -rf --one-file-system "$work"
  else
    if [ "$keep_root" = 1 ]; then
      echo "check_fresh_install: root kept in $root" >&2
    else
      rm -rf --one-file-system "$root"
    fi
    echo "check_fresh_install: logs kept in $logs" >&2
  fi
  exit $((rc ? rc : 0))
}
trap cleanup EXIT
current="start"
interrupted() { echo "check_fresh_install: FAILED: interrupted by SIG$1 during $current" >&2; exit "$2"; }
trap 'interrupted INT 130' INT
trap 'interrupted TERM 143' TERM
trap 'interrupted HUP 129' HUP

t_start=$SECONDS
section_start=$SECONDS
section() { section_start=$SECONDS; current=$*; echo; echo "=== fresh root: $* ==="; }
section_done() { say "$1 done in $((SECONDS - section_start)) s"; }

# --- 1. the bare root ------------------------------------------------------
section "bootstrap ($suite, mmdebstrap ${debstrap_args[*]})"
tarball="$work/bootstrap.tar"
if [ "$use_cache" = 1 ]; then
  cache="${ILNET_FRESH_CACHE:-/var/cache/ilnet-fresh-root}"
  key=$( { mmdebstrap --version; printf '%s\n' "${debstrap_args[@]}"; } | sha256sum | cut -c1-12)
  tarball="$cache/$suite-apt-$key.tar"
  mkdir -p "$cache"
  if [ -f "$tarball" ] && [ -s "$tarball" ] && [ -z "$(find "$tarball" -mmin +1440)" ]; then
    say "using the cached bootstrap $tarball (from $(date -r "$tarball" '+%F %T'))"
  else
    rm -rf "$tarball"
  fi
fi
if [ ! -f "$tarball" ]; then
  mmdebstrap "${debstrap_args[@]}" "$tarball.tmp.$$" >"$logs/bootstrap.log" 2>&1 || {
    rm -f "$tarball.tmp.$$"; tail -n 40 "$logs/bootstrap.log" >&2; die "bootstrap (mmdebstrap) failed"; }
  mv "$tarball.tmp.$$" "$tarball"
fi
tar --numeric-owner -xpf "$tarball" -C "$root" || die "unpacking $tarball failed"
[ "$use_cache" = 1 ] || rm -f "$tarball"
section_done bootstrap

# --- 2. what a fresh machine here has and a bare root lacks ----------------
section "network and CA trust store from the host"
declare -A carried=()
carry() {  # carry FILE: copy a host file into the root at the same path
  [ -f "$1" ] && [ -z "${carried[$1]:-}" ] || return 0
  carried[$1]=1
  mkdir -p "$root$(dirname "$1")"
  cp -L "$1" "$root$1"
  say "carried $1"
}
carry /etc/resolv.conf
for var in SSL_CERT_FILE NODE_EXTRA_CA_CERTS; do
  if [ -n "${!var:-}" ]; then carry "${!var}"; fi
done
# Local certificates: ca-certificates' postinst (setup.sh installs it) runs
# update-ca-certificates, which adds them to the bundle; run it now if present.
if [ -d /usr/local/share/ca-certificates ]; then
  mkdir -p "$root/usr/local/share/ca-certificates"
  cp -a /usr/local/share/ca-certificates/. "$root/usr/local/share/ca-certificates/"
  say "carried /usr/local/share/ca-certificates ($(find /usr/local/share/ca-certificates -name '*.crt' | wc -l) certificates)"
  if [ -x "$root/usr/sbin/update-ca-certificates" ]; then chroot "$root" update-ca-certificates >/dev/null; fi
fi
# npm's cafile: the root gets Debian's npm, whose global config is /etc/npmrc.
if command -v npm >/dev/null; then
  host_npmrc=$(npm config get globalconfig 2>/dev/null || true)
  cafile_line=$( [ -f "$host_npmrc" ] && grep -E '^[[:space:]]*cafile[[:space:]]*=' "$host_npmrc" | tail -n 1 || true)
  if [ -n "$cafile_line" ]; then
    echo "$cafile_line" >>"$root/etc/npmrc"
    carry "$(echo "${cafile_line#*=}" | xargs)"
    say "carried npm's $cafile_line (from $host_npmrc) into /etc/npmrc"
  fi
fi
section_done "carrying"

# --- 3. the clean clone and ../shared ---------------------------------------
section "git archive of HEAD ($head) and ../shared"
mkdir -p "$root/work/ilnet"
git -C "$repo" archive --format=tar HEAD | tar -x -C "$root/work/ilnet"
shared="$repo/../shared"
if [ -d "$shared" ]; then
  mkdir -p "$root/work/shared"
  cp -a "$shared/." "$root/work/shared/"
  chmod -R a-w "$root/work/shared"
  say "copied $(realpath "$shared") to /work/shared (read-only)"
else
  say "no ../shared beside $repo: the tests that need it will skip"
fi
section_done copying

# --- 4. the chroot -----------------------------------------------------------
bind() {  # bind HOSTPATH: bind-mount it at the same path in the root
  mkdir -p "$root$1"
  mount --bind "$1" "$root$1"
  mounted+=("$root$1")
}
bind /proc
bind /dev
bind /dev/pts
if [ -d /dev/shm ]; then bind /dev/shm; fi

root_env=(PATH=/usr/local/sbin:/usr/local/bin:/usr/sbin:/usr/bin:/sbin:/bin HOME=/root
          USER=root LOGNAME=root SHELL=/bin/bash LANG=C.UTF-8)
for var in SSL_CERT_FILE NODE_EXTRA_CA_CERTS CI; do
  if [ -n "${!var:-}" ]; then root_env+=("$var=${!var}"); fi
done
step() {  # step NAME COMMAND: run COMMAND in the root's /work/ilnet, log to logs/NAME.log
  local name=$1 cmd=$2
  section "$name: $cmd"
  # In the background, so that a TERM reaches the trap at once, not after the
  # step; each log line gets the time it was written.
  (chroot "$root" /usr/bin/env -i "${root_env[@]}" /bin/bash -c "cd /work/ilnet && $cmd" </dev/null 2>&1 |
     while IFS= read -r line; do printf '%(%T)T %s\n' -1 "$line"; done >"$logs/$name.log") &
  if ! wait $!; then
    echo "--- last 60 lines of $logs/$name.log ---" >&2
    tail -n 60 "$logs/$name.log" >&2
    die "step '$name' failed in the fresh root after $((SECONDS - section_start)) s ($cmd)"
  fi
  section_done "$name"
}

step setup "bash scripts/setup.sh"
step demo "./build/ilnet demo --max-frames 20 --no-progress"
out="$root/work/ilnet/demo_out/vtest_ilnet"
[ "$(wc -l <"$out.txt" 2>/dev/null)" = 20 ] || die "demo: $out.txt does not hold 20 boxes"
grep -q '"frames": 20' "$out.stats.json" 2>/dev/null && ! grep -q '"error"' "$out.stats.json" ||
  die "demo: $out.stats.json is missing, or not 20 frames without error"
[ -s "$out.mp4" ] || die "demo: $out.mp4 is missing or empty"
say "demo outputs present: 20 boxes, stats of 20 frames, $(stat -c %s "$out.mp4") bytes of video"
step test "bash scripts/test.sh"
grep -E 'tests passed|tests failed|Total Test time' "$logs/test.log" || true

status=ok
echo
say "PASSED on a bare $suite root (HEAD $head) in $((SECONDS - t_start)) s"
exit 0
}
