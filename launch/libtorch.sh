#!/usr/bin/env bash
# Installs a CPU libtorch for tch from PyPI wheels alone (no PyTorch site download) into a per-user
# cache keyed by version, idempotently, and prints the install directory on stdout.
#
#   launch/libtorch.sh          CPU libtorch assembled from the torch wheel (default)
#   launch/libtorch.sh --cuda   full torch wheel with its CUDA dependencies in a virtualenv; build
#                               against it with LIBTORCH_USE_PYTORCH=1 (see README)
#
# The torch wheel's libtorch_cpu.so needs libcudart.so.13 and libcupti.so.13 even on CPU, so those
# come from the nvidia-cuda-runtime and nvidia-cuda-cupti wheels; tch links `-ltorch`, which a tiny
# libtorch.so that depends on libtorch_cpu.so satisfies.
set -euo pipefail

TORCH_VERSION=2.13.0          # the version tch 0.26 expects
CUDA_RUNTIME_VERSION=13.0.96
CUDA_CUPTI_VERSION=13.0.85
CACHE_ROOT="${TENNIS_RL_CACHE:-${XDG_CACHE_HOME:-$HOME/.cache}/tennis-rl}"

log() { echo "[libtorch] $*" >&2; }

install_cuda() {
  local venv="$CACHE_ROOT/torch-$TORCH_VERSION-cuda"
  if [ ! -f "$venv/.complete" ]; then
    log "installing torch==$TORCH_VERSION with CUDA into $venv"
    python3 -m venv "$venv"
    "$venv/bin/pip" install --quiet "torch==$TORCH_VERSION"
    touch "$venv/.complete"
  fi
  echo "$venv"
}

install_cpu() {
  local dest="$CACHE_ROOT/libtorch-$TORCH_VERSION-cpu"
  if [ -f "$dest/.complete" ]; then
    echo "$dest"
    return
  fi
  work=$(mktemp -d "$CACHE_ROOT/.download.XXXXXX")
  trap 'rm -rf "$work"' EXIT
  log "downloading torch==$TORCH_VERSION and its CUDA runtime stubs (first run only, about 1 GB)"
  python3 -m pip download --quiet --no-deps --only-binary=:all: -d "$work/wheels" \
    "torch==$TORCH_VERSION" \
    "nvidia-cuda-runtime==$CUDA_RUNTIME_VERSION" \
    "nvidia-cuda-cupti==$CUDA_CUPTI_VERSION"
  log "unpacking"
  local stage="$work/libtorch"
  mkdir -p "$stage/lib" "$work/unzipped"
  for wheel in "$work"/wheels/*.whl; do
    python3 -m zipfile -e "$wheel" "$work/unzipped"
  done
  cp -r "$work/unzipped/torch/include" "$stage/include"
  # Only the CPU libraries: the CUDA ones are large and unused here.
  for lib in libtorch_cpu.so libc10.so libgomp.so.1 libshm.so libtorch_global_deps.so; do
    cp -a "$work/unzipped/torch/lib/$lib" "$stage/lib/"
  done
  find "$work/unzipped/nvidia" \( -name 'libcudart.so.13*' -o -name 'libcupti.so.13*' \) \
    -exec cp -a {} "$stage/lib/" \;
  for needed in libcudart.so.13 libcupti.so.13; do
    [ -e "$stage/lib/$needed" ] || { log "missing $needed after unpacking"; exit 1; }
  done
  # tch links -ltorch: a stub that pulls in libtorch_cpu.so (and finds it next to itself).
  echo 'void tennis_rl_libtorch_stub(void) {}' > "$work/stub.c"
  cc -shared -fPIC -o "$stage/lib/libtorch.so" "$work/stub.c" \
    -Wl,--no-as-needed -L"$stage/lib" -ltorch_cpu -lc10 -Wl,-rpath,'$ORIGIN'
  echo "$TORCH_VERSION" > "$stage/build-version"   # torch-sys checks it against the version it expects
  touch "$stage/.complete"
  rm -rf "$dest"
  mv "$stage" "$dest"
  echo "$dest"
}

mkdir -p "$CACHE_ROOT"
case "${1:-}" in
  --cuda) install_cuda ;;
  "") install_cpu ;;
  *) log "usage: $0 [--cuda]"; exit 2 ;;
esac
