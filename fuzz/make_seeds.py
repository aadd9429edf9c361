#!/usr/bin/env python3
"""Seed corpora for the fuzz harnesses, made at run time from ../shared/data and samples/.

Usage: make_seeds.py FUZZ_DIR OUT_DIR

Every FUZZ_DIR/NAME_fuzz.cpp names its seeds with lines
    // fuzz-seeds: GLOB [head=N | av2map=N | commonroad=N | lanelet2=N] [max=K] [smallest]
(GLOB relative to the repository root, the working directory). Each matching file (the K
first by name, or the K smallest) becomes OUT_DIR/NAME/<file name>, cut down so the fuzzer
mutates small inputs: head=N keeps the first N lines (a table's header and N-1 rows),
av2map=N keeps N lane segments of an AV2 map archive (and one drivable area and crossing),
commonroad=N keeps N lanelets and N obstacles of a CommonRoad file, each with at most 2N
trajectory states, lanelet2=N keeps N lanelets of a Lanelet2 OSM map with the
regulatory elements, ways and nodes they use; without one the file is copied as it is. A missing data folder gives no
seeds, not an error: the regression inputs in fuzz/regression/NAME are seeds as well.
"""
import glob
import json
import os
import re
import sys
import xml.etree.ElementTree as ET

SEED_LINE = re.compile(r"^//\s*fuzz-seeds:\s*(.+)$")


def head(data: bytes, lines: int) -> bytes:
    return b"".join(data.splitlines(keepends=True)[:lines])


def av2map(data: bytes, lanes: int) -> bytes:
    doc = json.loads(data)
    kept = dict(list(doc.get("lane_segments", {}).items())[:lanes])
    out = {"lane_segments": kept}
    for key in ("drivable_areas", "pedestrian_crossings"):
        out[key] = dict(list(doc.get(key, {}).items())[:1])
    return json.dumps(out, separators=(", ", ": ")).encode()


def commonroad(data: bytes, count: int) -> bytes:
    root = ET.fromstring(data)
    kinds = {"lanelet": 0, "dynamicObstacle": 0, "staticObstacle": 0, "obstacle": 0}
    for child in list(root):
        if child.tag in kinds:
            kinds[child.tag] += 1
            if kinds[child.tag] > count:
                root.remove(child)
                continue
            trajectory = child.find(".//trajectory")
            if trajectory is not None:
                states = trajectory.findall("state")
                for state in states[2 * count:]:
                    trajectory.remove(state)
        elif child.tag in ("intersection", "trafficSign", "trafficLight", "planningProblem"):
            root.remove(child)
    # Lanelets kept may name removed ones as neighbours: the reader drops those and warns.
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def lanelet2(data: bytes, count: int) -> bytes:
    root = ET.fromstring(data)
    relations = {r.get("id"): r for r in root.findall("relation")}
    lanelets = [r for r in relations.values()
                if any(t.get("k") == "type" and t.get("v") == "lanelet" for t in r.findall("tag"))][:count]
    keep_relations, keep_ways = set(), set()
    pending = list(lanelets)
    while pending:  # lanelets, then the regulatory elements they name
        relation = pending.pop()
        if relation.get("id") in keep_relations:
            continue
        keep_relations.add(relation.get("id"))
        for member in relation.findall("member"):
            if member.get("type") == "way":
                keep_ways.add(member.get("ref"))
            elif member.get("type") == "relation" and member.get("ref") in relations:
                pending.append(relations[member.get("ref")])
    keep_nodes = set()
    for way in root.findall("way"):
        if way.get("id") in keep_ways:
            keep_nodes.update(nd.get("ref") for nd in way.findall("nd"))
    for child in list(root):
        kept = {"relation": keep_relations, "way": keep_ways, "node": keep_nodes}.get(child.tag)
        if kept is not None and child.get("id") not in kept:
            root.remove(child)
    return ET.tostring(root, encoding="utf-8", xml_declaration=True)


def seeds_for(harness: str):
    with open(harness, encoding="utf-8") as f:
        for line in f:
            m = SEED_LINE.match(line.strip())
            if m:
                yield m.group(1).split()


def main() -> int:
    fuzz_dir, out_dir = sys.argv[1], sys.argv[2]
    total = 0
    for harness in sorted(glob.glob(os.path.join(fuzz_dir, "*_fuzz.cpp"))):
        name = os.path.basename(harness)[: -len("_fuzz.cpp")]
        target_dir = os.path.join(out_dir, name)
        os.makedirs(target_dir, exist_ok=True)
        made = 0
        for words in seeds_for(harness):
            pattern, options = words[0], words[1:]
            if pattern.startswith("../shared/data"):  # the tests' data, where they find it
                pattern = os.environ.get("PRIME_SHARED_DATA", "../shared/data") + pattern[len("../shared/data"):]
            limit = next((int(o[4:]) for o in options if o.startswith("max=")), 1000)
            files = sorted(glob.glob(pattern))
            if "smallest" in options:
                files.sort(key=os.path.getsize)
            for path in files[:limit]:
                with open(path, "rb") as f:
                    data = f.read()
                for option in options:
                    key, _, value = option.partition("=")
                    if key == "head":
                        data = head(data, int(value))
                    elif key == "av2map":
                        data = av2map(data, int(value))
                    elif key == "commonroad":
                        data = commonroad(data, int(value))
                    elif key == "lanelet2":
                        data = lanelet2(data, int(value))
                # Seeds from several folders can share a file name (tracks_city.csv).
                label = os.path.relpath(path).replace("../", "").replace("/", "_")
                with open(os.path.join(target_dir, label), "wb") as f:
                    f.write(data)
                made += 1
        print(f"{name}: {made} seeds")
        total += made
    print(f"{total} seeds in {out_dir}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
