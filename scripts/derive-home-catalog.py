#!/usr/bin/env python3
"""Derive foresight's home compatibility table from the published facts.

Reads ALFRED's object/receptacle table and ProcTHOR's receptacle placement statistics from
../shared/data (or the directory given as the first argument) and writes
workers/world/data/home-catalog.json: the pickable object types, and for every receptacle
type we furnish homes with, which pickable types may go in/on it and with what weight.

Rules (ours):
- pickable = an ALFRED object type that ALFRED allows in or on some receptacle;
- allowed(object, receptacle) = ALFRED allows it (under ALFRED's name for the receptacle)
  or ProcTHOR placed it there, and the object is pickable;
- weight = ProcTHOR's placement probability where ProcTHOR has one, else half the smallest
  ProcTHOR probability on that receptacle (or 1/len when ProcTHOR has no statistics);
- a receptacle whose statistics hold nothing pickable (Stool) borrows a similar one's (Chair).
Run it again whenever the facts or the name mapping change; the output is committed.
"""
import json
import pathlib
import sys

ROOT = pathlib.Path(__file__).resolve().parent.parent
DATA = pathlib.Path(sys.argv[1]) if len(sys.argv) > 1 else ROOT.parent / "shared" / "data"
OUT = ROOT / "workers" / "world" / "data" / "home-catalog.json"

# ProcTHOR receptacle name -> ALFRED receptacle name (None: ALFRED has no such receptacle).
ALFRED_NAME = {
    "ArmChair": "ArmChair", "BathtubBasin": "BathtubBasin", "Bed": "Bed", "Box": "Box",
    "Cabinet": "Cabinet", "Cart": "Cart", "Chair": None, "CoffeeMachine": "CoffeeMachine",
    "CoffeeTable": "CoffeeTable", "CounterTop": "CounterTop", "Desk": "Desk",
    "DiningTable": "DiningTable", "Drawer": "Drawer", "Dresser": "Dresser", "Fridge": "Fridge",
    "GarbageCan": "GarbageCan", "HandTowelHolder": "HandTowelHolder",
    "LaundryHamper": "LaundryHamper", "Microwave": "Microwave", "Ottoman": "Ottoman",
    "Safe": "Safe", "ShelvingUnit": "Shelf", "SideTable": "SideTable", "Sink": "SinkBasin",
    "Sofa": "Sofa", "Stool": None, "StoveBurner": "StoveBurner", "Toaster": "Toaster",
    "Toilet": "Toilet", "ToiletPaperHanger": "ToiletPaperHanger", "TowelHolder": "TowelHolder",
    "TVStand": "TVStand",
}

# Receptacles whose own statistics hold nothing pickable borrow those of a similar type.
BORROW = {"Stool": "Chair"}


def main():
    alfred = json.loads((DATA / "alfred" / "receptacle_objects.json").read_text())
    procthor = json.loads((DATA / "procthor" / "receptacles.json").read_text())
    types = set(alfred["object_types"])
    table = alfred["receptacle_objects"]
    pickable = sorted({o for objs in table.values() for o in objs} & types)
    receptacles = {}
    for name in sorted(ALFRED_NAME):
        alfred_name = ALFRED_NAME[name]
        allowed = set(table.get(alfred_name, [])) if alfred_name else set()
        stats = {o: v["p"] for o, v in procthor.get(name, {}).items() if o in pickable}
        if not stats and name in BORROW:
            stats = {o: v["p"] for o, v in procthor.get(BORROW[name], {}).items() if o in pickable}
        allowed |= set(stats)
        allowed &= set(pickable)
        if not allowed:
            continue
        floor = min(stats.values()) / 2 if stats else 1.0 / len(allowed)
        weights = {o: round(stats.get(o, floor), 6) for o in sorted(allowed)}
        receptacles[name] = {"alfred_name": alfred_name, "objects": weights}
    out = {
        "source": "derived by scripts/derive-home-catalog.py from ALFRED gen/constants.py "
        "(MIT) and ProcTHOR databases/receptacles.json (Apache-2.0)",
        "known_types": sorted(types | set(procthor)),
        "pickable": pickable,
        "receptacles": receptacles,
    }
    OUT.write_text(json.dumps(out, indent=1, sort_keys=True) + "\n")
    print(f"wrote {OUT}: {len(pickable)} pickable types, {len(receptacles)} receptacle types")


if __name__ == "__main__":
    main()
