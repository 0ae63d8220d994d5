#!/usr/bin/env python3
"""Ranks WOMD scenes for the route-following planning episodes of scenarios/planning/ and picks
the adversarial target of scenarios/adversarial_stop.yaml (see README.md here).

Usage (from the repository root; DATA_DIR defaults to ../shared/data, like $IMAPSIM_DATA):
  python3 scenarios/planning/select_planning_scenes.py [--data DATA_DIR] [--steps 60] [--count 24]
      ranks val/ scenes (then train/ when val/ has fewer than --count) and prints the table
  ... --write scenarios/planning
      also writes one YAML per chosen scene (the ones committed here were written this way)
  python3 scenarios/planning/select_planning_scenes.py --target FILE.json.gz
      lists the vehicles around the ego of FILE and names the adversarial target

Selection rule for a planning episode (start step 10, --steps steps long; all figures at step 10
around the ego = the SDC, metadata.sdc_track_index):
  1. the scene has WOMD metadata (so the ego is the SDC that the log's route belongs to) and a
     future (91 steps; the test-split files with 11 steps are skipped);
  2. the SDC is valid at every step 0 .. 10 + steps: a full 1 s history for the predictor's
     window and a logged route over the whole episode (reference: route);
  3. the SDC moves: speed > 3 m/s at step 10 (a parked SDC has no route to follow);
  4. the SDC keeps moving: its logged route over the episode is at least 20 m long (an SDC that
     stops for most of the episode is a wait-behind-a-leader test, which one target speed in the
     reward cannot express);
  5. at least 3 moving vehicles (speed > 1 m/s, valid, within 50 m of the SDC, SDC excluded):
     the agents the imap controller drives, so that the planner has someone to interact with;
  6. not the lane-change scene of scenarios/lane_change.yaml (train/tfrecord-00132-of-00150_246),
     which has its own task.
Order: every val/ scene that meets the rule (the IMAP policy that drives the others was trained
on train/; val/ scenes are unseen), then train/ scenes up to --count: turning manoeuvres first
(heading change over the episode >= 20 deg; rare in the data, so a benchmark of straight roads
would miss them), then straight ones. Within each group: more moving vehicles within 50 m first
(more interaction), then the SDC's speed (faster: less time to react), then the file name.

Adversarial target (--target): among the vehicles valid over the episode and moving at step 10,
  1. a vehicle in a same-direction lane next to the ego's (lateral offset 2..5 m, heading within
     20 deg of the ego's) and behind the ego or level with it (longitudinal offset -25..+2 m,
     rear bumper behind the ego's front): the ego can merge in front of it and brake, the
     paper's stop-a-car example (section 5.2);
  2. else the vehicle behind the ego in its own lane (|lateral| < 1.5 m, -40..0 m);
  nearest first. Prints the track id (objects[].id, else the index: the loader's rule).
"""
import argparse, glob, gzip, json, math, os, sys

T = 10  # WOMD's current step: the episodes start here (scenarios/README.md, start_step)
EXCLUDED = {"tfrecord-00132-of-00150_246"}  # scenarios/lane_change.yaml, adversarial_stop.yaml


def speed(o, t):
    return math.hypot(o["velocity"][t]["x"], o["velocity"][t]["y"])


def wrap(a):
    return math.atan2(math.sin(a), math.cos(a))


def track_id(o, index):
    return o["id"] if "id" in o else index  # env/io/womd_json.cc: the id, else the index


def ego_frame(e, t):
    ex, ey, eh = e["position"][t]["x"], e["position"][t]["y"], e["heading"][t]
    c, s = math.cos(eh), math.sin(eh)
    return lambda p: (c * (p["x"] - ex) + s * (p["y"] - ey), -s * (p["x"] - ex) + c * (p["y"] - ey)), eh


def analyse(path, steps):
    s = json.loads(gzip.open(path).read())
    objs, meta = s["objects"], s.get("metadata")
    n = len(objs[0]["valid"])
    row = dict(path=path, name=os.path.basename(path)[: -len(".json.gz")], steps=n, meta=meta is not None,
               agents=len(objs), ok=False, why="")
    if meta is None:
        row["why"] = "no metadata (no SDC)"
        return row
    if n < T + steps + 1:
        row["why"] = f"{n} steps"
        return row
    e = objs[meta["sdc_track_index"]]
    row["sdc_id"] = track_id(e, meta["sdc_track_index"])
    last = T + steps
    if not all(e["valid"][t] for t in range(0, last + 1)):
        row["why"] = f"SDC not valid over 0..{last}"
        return row
    row["ego_speed"] = speed(e, T)
    end = min(n - 1, last)
    seg = [e["position"][t] for t in range(T, end + 1)]
    row["route_m"] = sum(math.hypot(b["x"] - a["x"], b["y"] - a["y"]) for a, b in zip(seg, seg[1:]))
    row["mean_speed"] = sum(speed(e, t) for t in range(T, end + 1)) / (end - T + 1)
    turn = math.degrees(wrap(e["heading"][end] - e["heading"][T]))
    row["turn_deg"] = turn
    row["manoeuvre"] = "straight" if abs(turn) < 20 else ("left turn" if turn > 0 else "right turn")
    ex, ey = e["position"][T]["x"], e["position"][T]["y"]
    moving = near = 0
    for i, o in enumerate(objs):
        if i == meta["sdc_track_index"] or o["type"] != "vehicle" or not o["valid"][T]:
            continue
        if math.hypot(o["position"][T]["x"] - ex, o["position"][T]["y"] - ey) > 50:
            continue
        near += 1  # the agents.others set of the YAMLs (imap-driven, parked ones included)
        if speed(o, T) > 1.0:
            moving += 1
    row["moving_50m"] = moving
    row["vehicles_50m"] = near
    row["lights"] = len(s["tl_states"])
    if row["name"] in EXCLUDED:
        row["why"] = "the lane-change scene (scenarios/lane_change.yaml)"
    elif row["ego_speed"] <= 3.0:
        row["why"] = f"SDC at {row['ego_speed']:.1f} m/s"
    elif row["route_m"] < 20.0:
        row["why"] = f"SDC route {row['route_m']:.0f} m < 20 m"
    elif moving < 3:
        row["why"] = f"{moving} moving vehicles within 50 m"
    else:
        row["ok"] = True
    return row


def target(path, steps):
    s = json.loads(gzip.open(path).read())
    objs, meta = s["objects"], s["metadata"]
    e = objs[meta["sdc_track_index"]]
    to_ego, eh = ego_frame(e, T)
    last = min(len(e["valid"]) - 1, T + steps)
    cands = []
    print(f"{os.path.basename(path)}: ego id {track_id(e, meta['sdc_track_index'])} at {speed(e, T):.1f} m/s; "
          f"vehicles at step {T} in the ego frame (x ahead, y left):")
    for i, o in enumerate(objs):
        if i == meta["sdc_track_index"] or o["type"] != "vehicle" or not o["valid"][T]:
            continue
        x, y = to_ego(o["position"][T])
        dh = math.degrees(wrap(o["heading"][T] - eh))
        v = speed(o, T)
        whole = all(o["valid"][t] for t in range(T, last + 1))
        kind = ""
        if abs(dh) < 20 and v > 1.0 and whole:
            rear_gap = x + o["length"] / 2 - e["length"] / 2  # its front ahead of the ego's front?
            if 2.0 <= abs(y) <= 5.0 and -25.0 <= x <= 2.0 and rear_gap <= 2.0:
                kind = "adjacent lane, behind"
                cands.append((0, -x, track_id(o, i), kind))
            elif abs(y) < 1.5 and -40.0 <= x < 0.0:
                kind = "own lane, behind"
                cands.append((1, -x, track_id(o, i), kind))
        print(f"  id {track_id(o, i):6}  x {x:7.1f}  y {y:6.1f}  v {v:5.1f} m/s  heading {dh:6.1f} deg  "
              f"valid to {last}: {'yes' if whole else 'no '}  {kind}")
    if not cands:
        print("no target: no moving vehicle beside or behind the ego")
        return 1
    best = min(cands)
    print(f"adversarial_target: {best[2]}   ({best[3]}, {best[1]:.1f} m behind)")
    return 0


YAML = """\
# Planning episode {index:02d} of the route-following benchmark (scenarios/planning/README.md):
# WOMD {split}/ scene {name} ({manoeuvre}).
# At step 10 the ego (the SDC, track {sdc_id}) drives at {ego_speed:.1f} m/s; {moving} other vehicles move
# within 50 m of it ({near} vehicles there in all, every one driven by IMAP). Over the {seconds:.0f} s
# episode the log covers {route_m:.0f} m of its route (mean {mean_speed:.1f} m/s, heading change {turn_deg:+.0f} deg).
# Task: re-plan the SDC in closed loop with ILF-MPC so that it follows its logged route
# (lane term on the route, terminal heading of the route, speed held near the logged mean) while
# the vehicles within 50 m react to it through the +Map IMAP policy (models/imap_map.pt);
# everything else log-replays. Reduced real-time planner setting (3 s horizon, 64 samples).
# The scene is read from the shared data ($IMAPSIM_DATA, default ../shared/data), not copied.
# Chosen by scenarios/planning/select_planning_scenes.py (place {index} in its order; rule there).
name: planning_{index:02d}_{short}
scene: $IMAPSIM_DATA/womd/{split}/{name}.json.gz
start_step: 10
episode_steps: {steps}
agents:
  ego:
    controller: ilf_mpc
    params:
      predictor: imap
      model: ../../models/imap_map.pt
      horizon: 30
      samples: 64
      elites: 8
      iterations: 10
      replan_every: 2
      max_agents: 8
      reference: route
      target_heading: reference
      target_speed_mps: {target_speed:.1f}
      # planner reward weights (planners/reward.h), as flat reward.<term> keys
      reward.proximity: 1.0
      reward.heading: 1.0
      reward.accel: 0.05
      reward.yaw_rate: 0.5
      reward.lane: 0.5
      reward.collision: 100
      reward.offroad: 10
      reward.speed: 0.02
      reward.adversarial_speed: 0.0
      reward.min_distance_m: 1.0
  others: {{controller: imap, params: {{model: ../../models/imap_map.pt}}, radius_m: 50, types: [vehicle]}}
  rest: log_replay
rewards: {{progress: 1.0, collision: -10.0, offroad: -5.0, action_l2: -0.01}}
termination: {{collision: true, offroad: false}}
"""


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--data", default=os.environ.get("IMAPSIM_DATA") or
                    os.path.join(os.path.dirname(os.path.abspath(__file__)), "../../../shared/data"))
    ap.add_argument("--steps", type=int, default=60, help="episode length (steps of 0.1 s)")
    ap.add_argument("--count", type=int, default=24, help="scenes to keep")
    ap.add_argument("--write", metavar="DIR", help="write one YAML per chosen scene into DIR")
    ap.add_argument("--markdown", action="store_true", help="print the table as markdown")
    ap.add_argument("--target", metavar="FILE", help="pick the adversarial target of one scene")
    a = ap.parse_args()
    if a.target:
        return target(a.target, a.steps)

    chosen, counts = [], {}
    for split in ("val", "train"):
        files = sorted(glob.glob(os.path.join(a.data, "womd", split, "*.json.gz")))
        if not files:
            sys.exit(f"{a.data}/womd/{split}: no .json.gz scenes")
        rows = [analyse(f, a.steps) for f in files]
        # val/: one group; train/: turns before straight roads (rule above)
        ok = sorted((r for r in rows if r["ok"]), key=lambda r: (
            split == "train" and r["manoeuvre"] == "straight", -r["moving_50m"], -r["ego_speed"], r["name"]))
        counts[split] = (len(rows), len(ok))
        for r in ok:
            r["split"] = split
        chosen += ok[: a.count - len(chosen)]
        print(f"{split}/: {len(rows)} scenes, {len(ok)} meet the rule", file=sys.stderr)
        for r in rows:
            if not r["ok"]:
                print(f"  skipped {r['name']}: {r['why']}", file=sys.stderr)
        if len(chosen) >= a.count:
            break

    if a.markdown:
        print("| # | scene | split | ego speed (m/s) | moving vehicles < 50 m | all vehicles < 50 m | manoeuvre | route (m) | SDC track |")
        print("| --- | --- | --- | --- | --- | --- | --- | --- | --- |")
    for k, r in enumerate(chosen, 1):
        if a.markdown:
            print(f"| {k:02d} | `{r['name']}` | {r['split']} | {r['ego_speed']:.1f} | {r['moving_50m']} | {r['vehicles_50m']} | "
                  f"{r['manoeuvre']} ({r['turn_deg']:+.0f} deg) | {r['route_m']:.0f} | {r['sdc_id']} |")
        else:
            print(f"{k:02d} {r['split']:5s} {r['name']:45s} ego {r['ego_speed']:5.1f} m/s  moving<50m {r['moving_50m']:2d} (of {r['vehicles_50m']:2d})  "
                  f"{r['manoeuvre']:10s} {r['turn_deg']:+5.0f} deg  route {r['route_m']:5.0f} m  SDC {r['sdc_id']}  lights {r['lights']}")
        if a.write:
            short = r["name"].replace("tfrecord-", "").replace("-of-", "_of_")
            text = YAML.format(index=k, short=short, seconds=a.steps / 10, steps=a.steps, moving=r["moving_50m"], near=r["vehicles_50m"],
                               target_speed=r["mean_speed"], **{x: r[x] for x in (
                                   "split", "name", "manoeuvre", "sdc_id", "ego_speed", "route_m", "mean_speed",
                                   "turn_deg")})
            os.makedirs(a.write, exist_ok=True)
            with open(os.path.join(a.write, f"{k:02d}_{short}.yaml"), "w") as f:
                f.write(text)
    if len(chosen) < a.count:
        print(f"only {len(chosen)} scenes meet the rule", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
