#!/usr/bin/env python3
"""Compare two bench/backend_fingerprint JSON files (reference, candidate).

"exact" entries must agree to their tolerance relative to max(|reference|,
scale); "statistic" entries to their tolerance relative to |reference|
(docs/architecture.md, "GPU and CPU results: where the last bits differ").
Prints one line per entry and exits 1 if any differs by more.

Usage: scripts/compare_backends.py REFERENCE.json CANDIDATE.json
"""
import json
import sys


def load(path):
    with open(path) as f:
        text = f.read()
    return json.loads(text[text.index('{"benchmark":"backend_fingerprint"'):])


def main(argv):
    if len(argv) != 3:
        print(__doc__.strip(), file=sys.stderr)
        return 2
    ref, cand = load(argv[1]), load(argv[2])
    theirs = {e["name"]: e for e in cand["entries"]}
    failed = 0
    print(f"reference {ref['backend']} (perturbation {ref['perturbation']:g}) vs "
          f"candidate {cand['backend']} (perturbation {cand['perturbation']:g})")
    for e in ref["entries"]:
        name = e["name"]
        if name not in theirs:
            print(f"MISSING {name}")
            failed += 1
            continue
        a, b = e["value"], theirs[name]["value"]
        if e["kind"] == "exact":
            bound = e["tolerance"] * max(abs(a), e["scale"])
        else:
            bound = e["tolerance"] * abs(a)
        diff = abs(a - b)
        ok = diff <= bound
        failed += not ok
        rel = diff / max(abs(a), e["scale"], 1e-300)
        print(f"{'ok  ' if ok else 'FAIL'} {name:45s} {a:+.12e} {b:+.12e} rel {rel:.2e} (tol {e['tolerance']:g}, {e['kind']})")
    print(f"{len(ref['entries']) - failed} of {len(ref['entries'])} agree")
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
