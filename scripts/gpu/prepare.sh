#!/usr/bin/env bash
# Builds what scripts/gpu/check.sh runs on a GPU machine that cannot build (no crate
# registry there): the colony binary and the GPU test binaries, stripped, in
# target/gpu-check/ (about 40 MB; copy that folder along with the scripts).
set -euo pipefail
cd "$(dirname "$0")/../.."
out=target/gpu-check
rm -rf "$out" && mkdir -p "$out"
cargo build --release -p colony
cp target/release/colony "$out/colony"
# The test binaries of colony-gpu: their names carry a hash, found from cargo's messages.
cargo test --release -p colony-gpu --no-run --message-format=json 2>/dev/null |
  python3 -c '
import json, sys
for line in sys.stdin:
    try:
        m = json.loads(line)
    except ValueError:
        continue
    if m.get("reason") == "compiler-artifact" and m.get("executable") and m["target"]["kind"] == ["test"]:
        print(m["target"]["name"], m["executable"])
' | while read -r name exe; do cp "$exe" "$out/test-$name"; done
strip "$out"/* 2>/dev/null || true
ls -la "$out"
du -sh "$out"
