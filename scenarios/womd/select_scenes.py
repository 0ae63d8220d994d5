#!/usr/bin/env python3
"""Ranks WOMD scenes of shared/data for the default demo (see README.md here).

Usage: python3 scenarios/womd/select_scenes.py [DATA_DIR]   (default ../shared/data)
Per scene at the current step 10, around the ego (metadata.sdc_track_index):
  ego speed; moving vehicles (speed > 1 m/s, valid, within 50 m, ego excluded);
  same-direction lanes: lane centre lines passing within 12 m of the ego whose direction is
  within 20 deg of the ego heading, grouped by lateral offset (3 m apart = another lane).
"""
import glob, gzip, json, math, os, sys

data = sys.argv[1] if len(sys.argv) > 1 else os.path.join(os.path.dirname(__file__), "../../../shared/data")
T = 10


def parallel_lanes(scene, ex, ey, eh):
    offsets = []
    for r in scene["roads"]:
        if r["type"] != "lane" or len(r["geometry"]) < 2:
            continue
        g = r["geometry"]
        best = None
        for a, b in zip(g, g[1:]):
            dx, dy = b["x"] - a["x"], b["y"] - a["y"]
            l2 = dx * dx + dy * dy
            if l2 == 0:
                continue
            u = max(0.0, min(1.0, ((ex - a["x"]) * dx + (ey - a["y"]) * dy) / l2))
            cx, cy = a["x"] + u * dx, a["y"] + u * dy
            d = math.hypot(ex - cx, ey - cy)
            if best is None or d < best[0]:
                best = (d, dx, dy, cx, cy)
        if best is None or best[0] > 12:
            continue
        d, dx, dy, cx, cy = best
        ang = math.atan2(dy, dx) - eh
        ang = math.atan2(math.sin(ang), math.cos(ang))
        if abs(ang) > math.radians(20):
            continue
        # signed lateral offset of the lane from the ego (left positive)
        offsets.append(-math.sin(eh) * (cx - ex) + math.cos(eh) * (cy - ey))
    groups = []
    for o in sorted(offsets):
        if not groups or o - groups[-1][-1] > 3.0:
            groups.append([o])
        else:
            groups[-1].append(o)
    return [sum(g) / len(g) for g in groups]


rows = []
for f in sorted(glob.glob(os.path.join(data, "womd/*/*.json.gz"))):
    s = json.loads(gzip.open(f).read())
    objs = s["objects"]
    meta = s.get("metadata")
    steps = len(objs[0]["valid"])
    row = dict(file=os.path.relpath(f, data), steps=steps, meta=meta is not None, size_kb=os.path.getsize(f) // 1024,
               lights=len(s["tl_states"]), agents=len(objs))
    if meta is None:
        rows.append(row)
        continue
    e = objs[meta["sdc_track_index"]]
    ex, ey = e["position"][T]["x"], e["position"][T]["y"]
    eh = e["heading"][T]
    row["ego_speed"] = math.hypot(e["velocity"][T]["x"], e["velocity"][T]["y"])
    moving = 0
    for i, o in enumerate(objs):
        if i == meta["sdc_track_index"] or o["type"] != "vehicle" or not o["valid"][T]:
            continue
        if math.hypot(o["position"][T]["x"] - ex, o["position"][T]["y"] - ey) > 50:
            continue
        if math.hypot(o["velocity"][T]["x"], o["velocity"][T]["y"]) > 1.0:
            moving += 1
    row["moving_50m"] = moving
    row["lanes"] = parallel_lanes(s, ex, ey, eh)
    rows.append(row)

ok = [r for r in rows if r["meta"] and r["steps"] == 91 and r["ego_speed"] > 1 and 5 <= r["moving_50m"] <= 10
      and len(r["lanes"]) >= 2]
print(f"{len(rows)} scenes, {len(ok)} meet the default-demo requirement")
for r in sorted(ok, key=lambda r: (-len(r["lanes"]), r["size_kb"]))[:15]:
    print(f'{r["file"]:60s} {r["size_kb"]:5d} KB ego {r["ego_speed"]:5.1f} m/s moving<50m {r["moving_50m"]:2d} '
          f'lanes {[round(o, 1) for o in r["lanes"]]} lights {r["lights"]} agents {r["agents"]}')
print("with traffic lights:")
for r in sorted([r for r in rows if r["lights"] and r["meta"]], key=lambda r: r["size_kb"])[:5]:
    print(f'  {r["file"]:60s} {r["size_kb"]:5d} KB lights {r["lights"]} agents {r["agents"]} ego {r.get("ego_speed", 0):.1f}')
print("without metadata:")
for r in sorted([r for r in rows if not r["meta"] and r["steps"] == 91], key=lambda r: r["size_kb"])[:5]:
    print(f'  {r["file"]:60s} {r["size_kb"]:5d} KB agents {r["agents"]}')
