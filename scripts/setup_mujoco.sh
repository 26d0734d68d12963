#!/usr/bin/env bash
# Installs what the MuJoCo envs need into .mujoco/ (git-ignored), idempotently:
#   .mujoco/lib/libmujoco.so.3.17.0 (+ libmujoco.so)   the MuJoCo 3.17.0 library mujoco-rs 7 binds
#   .mujoco/walker2d.xml, .mujoco/hopper.xml, ...        Gymnasium 1.1.1's models of the v4 and v5 envs (table below)
# Both come from PyPI wheels (mujoco==3.17.0, gymnasium==1.1.1) and are checked by sha256.
# The models are self-contained XML files: no meshes, no <include>, builtin textures only.
# A user's own MUJOCO_DYNAMIC_LINK_DIR is respected (then only the model is fetched), and a
# system-wide MuJoCo 3.17.0 (pkg-config or the loader cache) is linked instead of downloaded.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
dest="$root/.mujoco"
lib_sha=23496b023ee80fb61ab71167e94bc649f9941710fde96b18bb8204fb332523ad
# Gymnasium 1.1.1's gymnasium/envs/mujoco/assets/NAME and its sha256 (the v4 and v5 envs' files).
models=(
    "walker2d.xml ac13373c7ac9003a5311c4704b314ed11149b3dd7600bbc02770487300f9ad2d"
    "walker2d_v5.xml 6bed53a6cc3ca73c4fe8ac3486d3b4228927264a6454f4ef16d3eed3c58bc09d"
    "hopper.xml 3ce93a055ffdcd83c0c701d2400768e40d2cbb9532f3c4ae33377c27f8b39f9e"
    "half_cheetah.xml 11797a5d69e8ac955e89ca6fdd3a0087f1c990094fda401ac51420de1b6c5494"
    "ant.xml cd5f83ef0ea35b0969e65d360c5bacd5b74ccaef6b27e4433b5168c605e3e2be"
    "humanoid.xml 85816f372c826d2094b4a598918233bd9c5843b2439119eece2733bdc2e0d073"
    "humanoidstandup.xml 9f72a3c4ef956d0d8b1fb555a6ae1a5c22334c5c58cf814ef987ea4d3880e8fc"
    "swimmer.xml 25b0d46bf5522920fea6a579353aee39d391ad9e2a0574b53f83704c11b21b12"
    "inverted_pendulum.xml 80910a9af85cd47072be82d6f92c5e6a115d0eecc3eb464e58542b285c89fb7f"
    "inverted_double_pendulum.xml 2b4eadf03bd79a8772abd4c1a626b5755747f841801a694ea9528cc49211ba46"
    "reacher.xml 3fabc64fc738326485a8231a9a649f784090a0c3d8215f8d2ccd6038b8e60cc4"
    "pusher_v5.xml 3c9a717f6d2cecd555ab9b78694dba71019fa233230c68c8197ebb07d6713879"
)

say() { echo "setup_mujoco: $*" >&2; }
sha_ok() { [ -f "$1" ] && [ "$(sha256sum "$1" | cut -d' ' -f1)" = "$2" ]; }

# Downloads wheel $1 (pip requirement) into $2 with pip, pinned to one exact build.
fetch_wheel() {
    local py
    py="$(command -v python3 || command -v python || true)"
    if [ -z "$py" ] || ! "$py" -m pip --version >/dev/null 2>&1; then
        say "python3 with pip is needed to fetch $1 from PyPI, and was not found."
        say "install it (Debian: apt-get install python3-pip), or set MUJOCO_DYNAMIC_LINK_DIR to a"
        say "folder holding libmujoco.so.3.17.0 and put Gymnasium 1.1.1's model XMLs (walker2d.xml, ...) in $dest/"
        exit 1
    fi
    if ! "$py" -m pip download --quiet --no-deps --only-binary=:all: \
        --python-version 3.11 --implementation cp --platform manylinux_2_28_x86_64 \
        -d "$2" "$1" >&2; then
        say "pip could not download $1 from PyPI (network or index problem, see above)."
        say "fetch the wheel by hand and unpack it, or set MUJOCO_DYNAMIC_LINK_DIR to an existing MuJoCo 3.17.0"
        exit 1
    fi
}

# Extracts member $2 of the only wheel matching $1 to file $3 (python's zipfile: no unzip needed).
extract() {
    python3 - "$1" "$2" "$3" <<'PY'
import glob, sys, zipfile
wheel = glob.glob(sys.argv[1])[0]
with zipfile.ZipFile(wheel) as z, open(sys.argv[3], "wb") as out:
    out.write(z.read(sys.argv[2]))
PY
}

mkdir -p "$dest/lib"
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# A system-wide MuJoCo 3.17.0 (pkg-config, else the loader cache), printed as a file path.
system_mujoco() {
    local dir
    if dir="$(pkg-config --exact-version=3.17.0 --variable=libdir mujoco 2>/dev/null)" \
        && [ -f "$dir/libmujoco.so.3.17.0" ]; then
        echo "$dir/libmujoco.so.3.17.0"
    elif command -v ldconfig >/dev/null; then
        ldconfig -p 2>/dev/null | awk '$1 == "libmujoco.so.3.17.0" { print $NF; exit }'
    fi
}

if [ -n "${MUJOCO_DYNAMIC_LINK_DIR:-}" ] && [ "$MUJOCO_DYNAMIC_LINK_DIR" != "$dest/lib" ]; then
    say "using MUJOCO_DYNAMIC_LINK_DIR=$MUJOCO_DYNAMIC_LINK_DIR"
elif sha_ok "$dest/lib/libmujoco.so.3.17.0" "$lib_sha"; then
    :
elif system_lib="$(system_mujoco)" && [ -n "$system_lib" ]; then
    # Linked, not copied: the build and the rpath use .mujoco/lib either way.
    say "using the system MuJoCo 3.17.0 at $system_lib (the parity traces were recorded with the PyPI build)"
    ln -sf "$system_lib" "$dest/lib/libmujoco.so.3.17.0"
else
    say "fetching MuJoCo 3.17.0 (PyPI wheel mujoco==3.17.0)"
    fetch_wheel mujoco==3.17.0 "$tmp"
    extract "$tmp/mujoco-3.17.0-*.whl" mujoco/libmujoco.so.3.17.0 "$tmp/libmujoco.so.3.17.0"
    if ! sha_ok "$tmp/libmujoco.so.3.17.0" "$lib_sha"; then
        say "libmujoco.so.3.17.0 from the wheel has an unexpected sha256 ($(sha256sum "$tmp/libmujoco.so.3.17.0" | cut -d' ' -f1)); not installed"
        exit 1
    fi
    mv "$tmp/libmujoco.so.3.17.0" "$dest/lib/libmujoco.so.3.17.0"
fi
ln -sf libmujoco.so.3.17.0 "$dest/lib/libmujoco.so"

# The wheel is fetched once, and only if some model is missing or has another sha256.
wheel_fetched=false
for entry in "${models[@]}"; do
    read -r name sha <<<"$entry"
    sha_ok "$dest/$name" "$sha" && continue
    if ! $wheel_fetched; then
        say "fetching the MuJoCo models (PyPI wheel gymnasium==1.1.1)"
        fetch_wheel gymnasium==1.1.1 "$tmp"
        wheel_fetched=true
    fi
    extract "$tmp/gymnasium-1.1.1-*.whl" "gymnasium/envs/mujoco/assets/$name" "$tmp/$name"
    if ! sha_ok "$tmp/$name" "$sha"; then
        say "$name from the wheel has an unexpected sha256 ($(sha256sum "$tmp/$name" | cut -d' ' -f1)); not installed"
        exit 1
    fi
    mv "$tmp/$name" "$dest/$name"
done
