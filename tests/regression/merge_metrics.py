"""Merges several metrics.json files into one, each under a prefix: merge_metrics.py OUT name=FILE ...
(so one baseline can hold the figures of several runs)."""
import json
import sys


def main():
    out, pairs = sys.argv[1], sys.argv[2:]
    merged = {}
    for pair in pairs:
        name, path = pair.split("=", 1)
        with open(path, encoding="utf-8") as f:
            merged[name] = json.load(f)
    with open(out, "w", encoding="utf-8") as f:
        json.dump(merged, f, indent=1)


if __name__ == "__main__":
    main()
