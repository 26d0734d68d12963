#!/usr/bin/env bash
# Installs what `cinder render` needs beyond the Rust build, idempotently (Debian/Ubuntu):
#   Mesa's software EGL and OpenGL (headless Walker2d-v4 frames through MuJoCo's renderer),
#   and ffmpeg (MP4 output, and the render tests that decode it).
# Pendulum-v1 GIFs and PNGs need none of it. Does nothing when everything is installed.
set -euo pipefail

packages=(libegl1 libegl-mesa0 libgl1-mesa-dri libgles2 ffmpeg)
say() { echo "setup_render: $*" >&2; }

missing=()
for p in "${packages[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
done
[ ${#missing[@]} -eq 0 ] && exit 0

if ! command -v apt-get >/dev/null; then
    say "cannot install ${missing[*]}: no apt-get here; install Mesa's EGL (libEGL, swrast DRI) and ffmpeg with this system's package manager"
    exit 1
fi
sudo=()
if [ "$(id -u)" -ne 0 ]; then
    command -v sudo >/dev/null || { say "installing ${missing[*]} needs root: run this script as root"; exit 1; }
    sudo=(sudo)
fi
say "installing ${missing[*]}"
if ! { "${sudo[@]}" apt-get update -qq && DEBIAN_FRONTEND=noninteractive "${sudo[@]}" apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null; }; then
    say "apt-get could not install ${missing[*]} (network or package index problem, see above)"
    exit 1
fi
