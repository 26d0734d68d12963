#!/usr/bin/env bash
# Builds and runs a crate that depends on cinder as a user's crate does (scripts/downstream/,
# copied to a temporary folder outside the repo, with `cinder-rl = { path = <repo> }`):
#   (a) default-features = false: a user-defined env trained with PPO. Built and run with no
#       MuJoCo variable and no LD_LIBRARY_PATH; its binary must not link libmujoco.
#   (b) the `mujoco` feature: Walker2d-v4 stepped, run with no LD_LIBRARY_PATH: the binary finds
#       libmujoco through the rpath its build.rs takes from DEP_CINDER_MUJOCO_LIB_DIR.
# (b) builds mujoco-rs, which needs MUJOCO_DYNAMIC_LINK_DIR: this script sets it to where
# scripts/setup_mujoco.sh installs MuJoCo (<repo>/.mujoco/lib) unless it is set already.
# The repo's Cargo.lock and target dir (CARGO_TARGET_DIR, else <repo>/target) are reused, so
# the dependencies are not built again, and the build is --offline: build the repo first.
set -euo pipefail

root="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
target="${CARGO_TARGET_DIR:-$root/target}"
lib_dir="${MUJOCO_DYNAMIC_LINK_DIR:-$root/.mujoco/lib}"

say() { echo "downstream_test: $*" >&2; }
fail() {
    say "FAILED: $*"
    exit 1
}

[ -f "$lib_dir/libmujoco.so.3.17.0" ] \
    || fail "no libmujoco.so.3.17.0 in $lib_dir: run scripts/setup_mujoco.sh, or set MUJOCO_DYNAMIC_LINK_DIR"
lib_dir="$(cd "$lib_dir" && pwd -P)"

tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT
crate="$tmp/cinder-downstream"
cp -r "$root/scripts/downstream" "$crate"
sed -i "s|@CINDER_PATH@|$root|" "$crate/Cargo.toml"
cp "$root/Cargo.lock" "$crate/Cargo.lock"
cd "$crate"

# cargo build --release --offline of the downstream crate into the shared target dir, without
# LD_LIBRARY_PATH or MUJOCO_DYNAMIC_LINK_DIR; "VAR=value" words first set variables for it.
build() {
    local vars=()
    while [[ "${1:-}" == *=* ]]; do
        vars+=("$1")
        shift
    done
    env -u LD_LIBRARY_PATH -u MUJOCO_DYNAMIC_LINK_DIR CARGO_TARGET_DIR="$target" "${vars[@]}" \
        cargo build --release --offline --quiet "$@" || fail "cargo build $*"
}

say "(a) cinder without default features: a user-defined env trained with PPO"
build --bin cinder_downstream_custom_env
bin="$target/release/cinder_downstream_custom_env"
if ldd "$bin" | grep libmujoco >/dev/null; then
    fail "$bin links libmujoco although cinder was built without the mujoco feature: $(ldd "$bin" | grep libmujoco)"
fi
env -u LD_LIBRARY_PATH -u MUJOCO_DYNAMIC_LINK_DIR "$bin" || fail "$bin failed (see above)"

say "(b) cinder with the mujoco feature (MUJOCO_DYNAMIC_LINK_DIR=$lib_dir): Walker2d-v4 stepped"
build MUJOCO_DYNAMIC_LINK_DIR="$lib_dir" --bin cinder_downstream_walker2d --features mujoco
bin="$target/release/cinder_downstream_walker2d"
mujoco_line="$(env -u LD_LIBRARY_PATH ldd "$bin" | grep libmujoco || true)"
case "$mujoco_line" in
    *"=> $lib_dir/libmujoco.so.3.17.0"*) ;;
    *) fail "$bin does not find libmujoco in $lib_dir by its rpath: ldd says '${mujoco_line:-no libmujoco}'" ;;
esac
env -u LD_LIBRARY_PATH -u MUJOCO_DYNAMIC_LINK_DIR "$bin" || fail "$bin failed (see above)"

say "passed"
