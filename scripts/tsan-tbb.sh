#!/usr/bin/env bash
# Builds Debian 12's oneTBB (the source package of the libtbb12 the project links, with
# Debian's patches) under ThreadSanitizer, so that a TSan run sees the ordering TBB's own
# scheduler provides (Debian's libtbb.so is not instrumented: every hand-over inside it looks
# like a race). The result is a drop-in libtbb.so.12 (same version and soname as the system's)
# that scripts/sanitize.sh puts first on LD_LIBRARY_PATH when IDVO_TSAN_TBB names it.
#
#   scripts/tsan-tbb.sh [PREFIX]        (default <root>/build-tbb-tsan; ~5 minutes on 2 cores)
#
# The sources come from Debian's archive (deb.debian.org's pool, the only place this machine
# reaches), checked against the SHA-256 sums of the package's .dsc; nothing is installed
# system-wide.
set -euo pipefail
root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="${1:-$root/build-tbb-tsan}"
version=2021.8.0
debian_rev=2+deb12u1
pool=http://deb.debian.org/debian/pool/main/o/onetbb
orig="onetbb_${version}.orig.tar.xz"
deb="onetbb_${version}-${debian_rev}.debian.tar.xz"
declare -A sha256=(
  [$orig]=7e9111b8bb59c8800bf6d0b06afe7b0891937443d2dae1ee1101c8e2ede6a7ef
  [$deb]=b83a270205b38cdf66972fa1467c3e29493b88b92ecacf4f3672e87d67199df5
)
installed="$(dpkg-query -W -f '${Version}' libtbb12 2>/dev/null || true)"
if [[ -n "$installed" && "$installed" != "${version}-${debian_rev}" ]]; then
  echo "tsan-tbb.sh: the system's libtbb12 is $installed, this script builds ${version}-${debian_rev}:" \
    "update the version and checksums above" >&2
  exit 2
fi

work="$prefix/src"
mkdir -p "$work"
for f in "$orig" "$deb"; do
  if [[ ! -f "$work/$f" ]] || ! echo "${sha256[$f]}  $work/$f" | sha256sum -c --quiet - 2>/dev/null; then
    curl -fsS -o "$work/$f.part" "$pool/$f"
    mv "$work/$f.part" "$work/$f"
  fi
  echo "${sha256[$f]}  $work/$f" | sha256sum -c --quiet - ||
    { echo "tsan-tbb.sh: $work/$f: SHA-256 does not match the package's .dsc" >&2; exit 2; }
done
tree="$work/oneTBB-$version"
if [[ ! -f "$tree/.idvo-patched" ]]; then
  rm -rf "$tree"
  tar -xf "$work/$orig" -C "$work"
  tar -xf "$work/$deb" -C "$tree"
  while read -r patch; do
    [[ -z "$patch" || "$patch" == \#* ]] && continue
    patch -d "$tree" -p1 -s <"$tree/debian/patches/$patch"
  done <"$tree/debian/patches/series"
  touch "$tree/.idvo-patched"
fi
# The project's TSan build uses the default C++ compiler (GCC's libtsan): so does this one, a
# second TSan runtime would not mix. tbbmalloc is left out (the project does not link it).
cmake -S "$tree" -B "$prefix/build" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo \
  -DTBB_SANITIZE=thread -DTBB_TEST=OFF -DTBBMALLOC_BUILD=OFF -DTBB_STRICT=OFF \
  -DCMAKE_INSTALL_PREFIX="$prefix" >"$prefix/configure.log"
cmake --build "$prefix/build" -j "${IDVO_TSAN_TBB_JOBS:-2}" >"$prefix/build.log"
cmake --install "$prefix/build" >"$prefix/install.log"
lib="$(find "$prefix" -path "$prefix/build" -prune -o -name 'libtbb.so.12' -print | head -1)"
echo "tsan-tbb.sh: $lib (ThreadSanitizer); use it with IDVO_TSAN_TBB=$(dirname "$lib")"
