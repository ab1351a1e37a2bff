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
