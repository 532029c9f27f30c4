#!/usr/bin/env python3
"""Counts schemathesis' requests per execution path by status class, from its HAR report:
how many generated cases reached each process and how many it answered 2xx."""
import collections, json, re, sys

har = json.load(open(sys.argv[1]))
known = set(sys.argv[2:])
counts = collections.defaultdict(collections.Counter)
for entry in har["log"]["entries"]:
    url = entry["request"]["url"]
    m = re.search(r"/processes/([^/?]+)/execution", url)
    if not m or entry["request"]["method"] != "POST" or (known and m.group(1) not in known):
        continue
    status = entry["response"]["status"]
    counts[m.group(1)][f"{status // 100}xx" if status != 422 else "422"] += 1
print(f"{'process':<14}{'cases':>7}{'2xx':>7}{'422':>7}{'4xx':>7}{'5xx':>7}")
for process in sorted(counts):
    c = counts[process]
    print(f"{process:<14}{sum(c.values()):>7}{c['2xx']:>7}{c['422']:>7}{c['4xx']:>7}{c['5xx']:>7}")
