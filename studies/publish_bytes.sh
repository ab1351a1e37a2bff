#!/usr/bin/env bash
# The learner's outgoing bytes against --publish-every: the main job (`launch/local.sh --quick`,
# two actors, the paper preset) at publish-every 10, 100 (the default) and 1000 updates, each
# run's weight snapshots and flow signals a second from the learner's last line (what it
# published, before any fan-out). Writes docs/results/scale/publish-every.md. About two minutes.
#
#   studies/publish_bytes.sh
set -euo pipefail
cd "$(dirname "$0")/.."
out=docs/results/scale/publish-every.md
mkdir -p "$(dirname "$out")"
{
  echo "# The learner's outgoing bytes against --publish-every (studies/publish_bytes.sh)"
  echo
  echo "The main job, \`launch/local.sh --quick -- --publish-every K\` (60 matches, two actors, the"
  echo "paper preset); what the learner published, before any fan-out."
  echo
  echo "| --publish-every | updates/s | snapshots/s | snapshot MB/s | flow signals/s | flow kB/s |"
  echo "|---|---|---|---|---|---|"
} > "$out"
for every in 10 100 1000; do
  run_id="publish-every-$every-$(date -u +%Y%m%dT%H%M%SZ)"
  launch/local.sh --quick --run-id "$run_id" -- --publish-every "$every" > /dev/null 2>&1
  line=$(grep "learner stopped" "runs/$run_id/logs/learner.log" | tail -1)
  value() { echo "$line" | grep -o " $1=[0-9.e+-]*" | cut -d= -f2; }
  python3 -c "
s, u, n, b, f, fb = map(float, '$(value seconds) $(value updates_per_second) $(value snapshots) $(value snapshot_bytes) $(value flows) $(value flow_bytes)'.split())
print(f'| $every | {u:.0f} | {n / s:.1f} | {b / s / 1e6:.2f} | {f / s:.0f} | {fb / s / 1e3:.1f} |')
" >> "$out"
done
cat "$out"
