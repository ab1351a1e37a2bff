"""The summary of one studies/wire_cuts.sh run: what each subscriber received, and each payload
that was not as sent (once, however many subscribers got it), its pieces named.

    python3 studies/wire_cuts_summary.py OUT CUTS PUBLISHERS BYTES EVERY_MS DOWN_BYTES
"""
import csv
import json
import sys

out, cuts, publishers, sizes, every_ms, down_bytes = sys.argv[1:]
lines = [json.loads(line) for line in open(f"{out}/lines.jsonl")]
sent = {line["id"]: line["sent"] for line in lines if line.get("role") == "publish"}
subscribers = sorted({line.get("file", "subscribe-up") for line in lines if line.get("role") == "subscribe"})
damaged = {}
for line in lines:
    if "pieces" in line:
        name = line["pieces"][0].split(" words")[0]
        damaged.setdefault((line["not_as_sent"], name, line["bytes"]), []).append(line)

with open(f"{out}/summary.md", "w") as f:
    f.write("# Cut links, Zenoh alone (studies/wire_cuts.sh)\n\n")
    f.write(f"- {publishers} publishers in a namespace behind a host router, payloads of {sizes} bytes every "
            f"{every_ms} ms each; the host's link to the hub cut {cuts} times (4-10 s each)\n")
    if int(down_bytes):
        f.write(f"- and the other way, as the weights go: one publisher (id 200) beside the hub, {down_bytes} bytes "
                "every 50 ms, and a subscriber in the namespace on the host router\n")
    f.write(f"- sent, by publisher: {sent} (messages published while no route existed are dropped by Zenoh: "
            "`skipped` below)\n\n")
    f.write("| subscriber | key | intact | not as sent | skipped | repeated or late |\n|---|---|---|---|---|---|\n")
    for line in lines:
        if line.get("role") == "subscribe":
            where = {"subscribe-up": "beside the hub", "subscribe-down": "in the namespace"}[line.get("file", "subscribe-up")]
            f.write(f"| {where} | {line['key']} | {line['intact']} | {line['not_as_sent']} | {line['skipped']} | "
                    f"{line['repeated_or_late']} |\n")
    f.write(f"\nPayloads not as sent: {len(damaged)} distinct")
    f.write(":\n\n" if damaged else ".\n")
    for (key, name, size), copies in damaged.items():
        pieces = copies[0]["pieces"]
        got = ", ".join(sorted({c.get("file", "subscribe-up") for c in copies}))
        f.write(f"- {key}, {size} bytes, received by {got}: {pieces[0]} as sent, then {len(pieces) - 1} runs of "
                f"words that are no word of it (first: {'; '.join(pieces[1:4])}; ...)\n")
    try:
        memory = list(csv.DictReader(open(f"{out}/memory.csv")))
    except FileNotFoundError:
        memory = []
    if memory:
        f.write("\nResident memory (MiB) before the first cut and after each cut's link came back (memory.csv):\n\n")
        f.write("| after cut | hub | host router |\n|---|---|---|\n")
        step = max(1, len(memory) // 10)
        for row in memory[::step] + ([memory[-1]] if (len(memory) - 1) % step else []):
            f.write(f"| {row['cut']} | {row['hub_mib']} | {row['host_router_mib']} |\n")
print(open(f"{out}/summary.md").read())
