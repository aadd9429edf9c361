#!/usr/bin/env python3
"""Writes samples/splits/shared_data.json, the fixed scene-level split of ../shared/data.

Run from the repository root after building `prime`:
    python3 samples/splits/make_shared_data_split.py build/bin/prime ../shared/data
The split is by hand-chosen groups, not random windows: a group is a whole map (NGSIM:
road + map number, every configuration of it together; German recordings: location + map
number, the cooperative 'C-' cut with its source recording), a whole AV2 log, or an AV2 city
(forecasting scenarios). The validation groups were picked so that every source keeps about
15 % of its Argoverse-1-setting samples and the Argoverse 2 setting (5 s + 6 s) has samples of
freeway (US-101), urban German (inD) and AV2 sensor data on the validation side. INTERACTION
has one recording (EP0, an unsignalised US intersection): it is validation, a map, country and
dataset that no model trained on this split has seen.
"""
import json
import re
import subprocess
import sys

VALIDATION_GROUPS = {
    # NGSIM freeway maps (every configuration of each), Peachtree 3, Lankershim 1.
    "USA_US101-3", "USA_US101-14", "USA_US101-24", "USA_US101-26", "USA_Peach-3", "USA_Lanker-1",
    # inD Aachen Bendplatz (the only German recording with 5 s + 6 s windows at 10 Hz).
    "DEU_AachenBendplatz-1",
    # AV2: sensor log adcf7d18; the Austin forecasting scenarios (one has no future: test split).
    "adcf7d18-0510-35b0-a2fa-b4cea13a6d76", "av2-city-austin",
    # INTERACTION: the one recorded location.
    "DR_USA_Intersection_EP0",
}
# Readers that the formats branch adds; named here so the recording lands on one side.
EXTRA_TRAIN_IDS = ["DEU_A9-3_1_T-1"]
AV2_CITY = {  # forecasting scenarios by city (their README)
    "0a1e6f0a-1817-4a98-b02e-db8c9327d151": "austin",
    "0a0af725-fbc3-41de-b969-3be718f694e2": "austin",
    "0a0a2bb7-c4f4-44cd-958a-9ee15cb34aca": "pittsburgh",
}


def group_of(scene_id):
    if scene_id in AV2_CITY:
        return "av2-city-" + AV2_CITY[scene_id]
    m = re.match(r"^(DR_.+)_\d{3}$", scene_id)  # INTERACTION: DR_USA_Intersection_EP0_000 -> its location
    if m:
        return m.group(1)
    name = scene_id[2:] if scene_id.startswith("C-") else scene_id
    m = re.match(r"^([A-Z]{3}_[^_]+)_", name)  # USA_US101-13_4_T-1 -> USA_US101-13
    return m.group(1) if m else scene_id


def main():
    prime, data = sys.argv[1], sys.argv[2]
    scenes = json.loads(subprocess.run([prime, "data", "ls", "--data", data, "--json"], check=True,
                                       capture_output=True, text=True).stdout)
    ids = sorted({s["id"] for s in scenes})
    split = {
        "name": "shared_data",
        "doc": " ".join(__doc__.split()) + " Validation groups: " + ", ".join(sorted(VALIDATION_GROUPS)) +
               ". Listed for readers other branches add (train side): " + ", ".join(EXTRA_TRAIN_IDS) + ".",
        "train": sorted([i for i in ids if group_of(i) not in VALIDATION_GROUPS] + EXTRA_TRAIN_IDS),
        "val": [i for i in ids if group_of(i) in VALIDATION_GROUPS],
    }
    with open("samples/splits/shared_data.json", "w") as out:
        json.dump(split, out, indent=1)
        out.write("\n")


if __name__ == "__main__":
    main()
