# yaml-language-server: $schema=../../schemas/sim-scenario.schema.json
# The paper's simulation (Fusaro et al. 2021, Sec. III) in the sim backend, weight setting 2:
# ergonomics only (xi = 1): the riskiest lifts for the worker first, box1 -> box2 -> press ->
# laser; the plan changes only when the worker takes the laser cutter; the robot does box1, box2,
# press (Fig. 5, 6b).
#
#   costbt run trees/paper/simulation.xml --backend sim --scenario trees/paper/simulation-ergonomics.scenario.yaml --trace out/sim-ergonomics.jsonl
#
# The cell (the paper gives no geometry; this layout is costbt's, top view, metres; the task
# positions are in trees/paper/simulation.xml, examples/README.md explains the four plans):
#
#   y
#   ^
#   |                                                   [box2 z=0.3, 8 kg]  (3.5, 1.8)
#   |    B goal box (0.5, 1.5, 0.8)                                             shelf
# 1 |      R robot start (1.0, 1.0)
#   |                                                   [box1 z=1.6, 10 kg] (3.5, 0.4)
# 0 +--[press (0.5, 0, 0.95), 4 kg]------[laser (2.5, 0, 0.95), 1 kg]------ workbench ---> x
#   |                                                   W worker's station (3.6, -0.9)
#
# The worker is in the cell from the start and always takes the laser cutter at t = 10 s.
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
    enters_at: [3.6, -0.9, 0.0]
    intentions:
      - {at: 10.0, claim: laser}
blackboard: {weight_setting: 2}
