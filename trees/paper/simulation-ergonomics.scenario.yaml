# yaml-language-server: $schema=../../schemas/sim-scenario.schema.json
# The paper's simulation (Fusaro et al. 2021, Sec. III) in the sim backend, weight setting 2:
# ergonomics only (xi = 1): the riskiest task for the worker first; the plan changes
# only when the worker takes the laser cutter (Fig. 5, 6b).
#
#   costbt run trees/paper/simulation.xml --backend sim --scenario trees/paper/simulation-ergonomics.scenario.yaml --trace out/sim-ergonomics.jsonl
#
# The cell (the paper gives no geometry; this layout is costbt's, top view, metres):
#
#   y
#   ^
#   |   robot start (1.0, 1.0)      goal box (0.5, 1.5, 0.8)
# 1 |   R                        B                     [box1 z=1.6]  shelf (3.5, 1.0)
#   |                                                  [box2 z=0.3]
# 0 +--[press (0.5, 0, 0.95)]-----------[laser (2.5, 0, 0.95)]------ workbench ---> x
#   |                                      W  worker's station (2.8, -0.7)
#
# The worker is in the cell from the start and always takes the laser cutter at t = 5 s.
period: 0.1
duration: 300
seed: 0
robot: {start: [1.0, 1.0, 0.8], speed: 0.5, pick_time: 3, place_time: 3}
box: [0.5, 1.5, 0.8]
workers:
  - id: worker
    speed: 1.0
    pick_time: 2
    place_time: 2
    landmarks: {shoulder: 1.41, waist: 1.03, knee: 0.48}
    presence: [[0.0, null]]
    enters_at: [2.8, -0.7, 0.0]
    intentions:
      - {at: 5.0, claim: laser}
blackboard: {weight_setting: 2}
