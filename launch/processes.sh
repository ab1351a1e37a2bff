# Sourced by the launch scripts: the processes a script starts, kept by pid (`pids+=("$!")`) and
# all stopped (SIGTERM, then waited for) when it exits or is interrupted; and the wait for a
# router to start routing.
pids=()
stop_all() {
  for pid in "${pids[@]}"; do kill -TERM "$pid" 2> /dev/null || true; done
  for pid in "${pids[@]}"; do wait "$pid" 2> /dev/null || true; done
  pids=()
}
trap stop_all EXIT
trap 'echo "interrupted: stopping every process this started"; exit 130' INT TERM

# Waits up to 10 s for the router logging into $1 to say it is routing.
wait_for_router() {
  for _ in $(seq 100); do grep -q routing "$1" && break; sleep 0.1; done
  grep -q routing "$1" || { echo "error: the router did not start: see $1" >&2; exit 1; }
}
