#!/usr/bin/env bash
# Install what the build and the tests need on a fresh Debian machine:
# - Debian packages: fonts-dejavu-core (figure labels), libclang-dev (bindgen of the `fmi` crate's
#   fmi-sys, used by the Rust importer tests), libtbb12 (the ecos library of ecospy,
#   tests/python/test_ecos.py), gcc-mingw-w64-x86-64 (the linker of the win64 FMU binaries and of
#   the Windows `hill`), mingw-w64-x86-64-dev (the mingw-w64 C headers, which bindgen of fmi-sys
#   reads when `hill` is built for x86_64-pc-windows-gnu, docs/master.md) and wine64 (runs the
#   win64 binaries and the Windows `hill` in the tests); qemu-user (runs aarch64 Linux programs) and
#   gcc-aarch64-linux-gnu (the linker of the aarch64 test programs, with the aarch64 glibc of
#   libc6-arm64-cross that qemu loads them with), for scripts/test-aarch64.sh;
# - the rustup targets of the FMU platforms (x86_64-pc-windows-gnu, aarch64-unknown-linux-gnu,
#   x86_64-apple-darwin, aarch64-apple-darwin) and cargo-zigbuild (links the linux64 and
#   aarch64-linux binaries against a glibc 2.17 floor and the universal2 macOS dylibs, with zig
#   from the venv's `ziglang`);
# - the Python venv with the pinned packages of requirements.txt.
# A step that fails stops the script with its message: packaging never ships fewer platforms.
set -euo pipefail
cd "$(dirname "$0")/.."
need=()
for pkg in libclang-dev fonts-dejavu-core libtbb12 gcc-mingw-w64-x86-64 mingw-w64-x86-64-dev wine64 \
  qemu-user gcc-aarch64-linux-gnu libc6-arm64-cross; do
  dpkg -s "$pkg" >/dev/null 2>&1 || need+=("$pkg")
done
if [ ${#need[@]} -gt 0 ]; then
  echo "setup: installing Debian packages: ${need[*]}"
  apt-get update -qq
  DEBIAN_FRONTEND=noninteractive apt-get install -y -qq "${need[@]}" >/dev/null
fi
targets=(x86_64-pc-windows-gnu x86_64-apple-darwin aarch64-apple-darwin aarch64-unknown-linux-gnu)
sysroot="$(rustc --print sysroot)"
for t in "${targets[@]}"; do
  if [ ! -d "$sysroot/lib/rustlib/$t/lib" ]; then
    echo "setup: rustup target add $t"
    rustup target add "$t"
  fi
done
if ! cargo zigbuild --help >/dev/null 2>&1; then
  echo "setup: cargo install cargo-zigbuild"
  cargo install --locked --quiet cargo-zigbuild@0.25.0
fi
if [ ! -x .venv/bin/python ]; then
  python3 -m venv .venv
fi
.venv/bin/pip install -q --disable-pip-version-check -r requirements.txt
