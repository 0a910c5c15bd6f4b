# yaml-language-server: $schema=../../schemas/sim-scenario.schema.json
# The paper's second experiment (Fusaro et al. 2021, Sec. IV, Fig. 12, 13b): the robot starts alone
# (rho = 1) and takes gear2, the closest part. While it puts gear2 in the box the worker walks in
# (t = 8 s) and is detected: the weights switch to eta = .51, rho = .49, xi = .6 and the stator
# becomes the cheapest task. On the phone the worker chooses the rotor (t = 9 s), then gear1 once
# the rotor is boxed; the robot leaves both to the worker and boxes the stator.
#
#   costbt run trees/paper/experiment.xml --backend sim --scenario trees/paper/cooperative.scenario.yaml --trace out/cooperative.jsonl
#
# The cell (the paper gives no geometry; this layout is costbt's, top view, metres):
#
#   y
#   ^
# 1.6|                                              [stator z=0.4]
# 1.4|  [gear2 z=0.8]                                              shelf (x = 2)
# 1.2|        C  robot start, cooperative (0.5, 1.2)
# 1.0|W [rotor z=0.8]  table (x = 0)                [gear1 z=1.5]
#   |  worker enters at (-0.8, 1.0)                     A  robot start, autonomous (2.4, 0.6)
# 0 +---------------------[box (1.0, 0.0, 0.8)]------------------> x
#
# The robot's position is its arm's base, 0.8 m above the floor (distances R are measured from it).
period: 0.1
duration: 300
seed: 0
robot: {start: [0.5, 1.2, 0.8], speed: 0.5, pick_time: 3, place_time: 3}
box: [1.0, 0.0, 0.8]
workers:
  - id: worker
    speed: 1.2
    pick_time: 1.5
    place_time: 1.5
    stature: 1.75
    presence: [[8.0, null]]
    enters_at: [-0.8, 1.0, 0.0]
    intentions:
      - {at: 9.0, claim: rotor}
      - {after: rotor, claim: gear1}
