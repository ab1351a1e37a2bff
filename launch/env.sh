# Sourced by the launch scripts (and by hand: `source launch/env.sh`): installs libtorch if it is
# missing and points tch's build and the dynamic linker at it.
#   TENNIS_RL_CUDA=1 source launch/env.sh   builds against the CUDA torch wheel instead.
_launch_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
if [ "${TENNIS_RL_CUDA:-0}" = 1 ]; then
  _torch_venv="$("$_launch_dir/libtorch.sh" --cuda)" || return 1
  export LIBTORCH_USE_PYTORCH=1
  export PATH="$_torch_venv/bin:$PATH"
  _torch_lib="$("$_torch_venv/bin/python" -c 'import os, torch; print(os.path.join(os.path.dirname(torch.__file__), "lib"))')"
  export LD_LIBRARY_PATH="$_torch_lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
else
  LIBTORCH="$("$_launch_dir/libtorch.sh")" || return 1
  export LIBTORCH
  export LD_LIBRARY_PATH="$LIBTORCH/lib${LD_LIBRARY_PATH:+:$LD_LIBRARY_PATH}"
fi
unset _launch_dir _torch_venv _torch_lib

# Installs Debian's PACKAGE once if COMMAND is missing, where this runs as root with apt:
#   debian_package chromium chromium
# Returns non-zero if the command is still missing.
debian_package() {
  if ! command -v "$2" > /dev/null && command -v apt-get > /dev/null && [ "$(id -u)" -eq 0 ]; then
    echo "installing $1 (Debian's package)"
    { apt-get install -y --no-install-recommends "$1" ||
      { apt-get update && apt-get install -y --no-install-recommends "$1"; }; } > /dev/null 2>&1
  fi
  command -v "$2" > /dev/null
}
