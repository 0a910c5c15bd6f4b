# yaml-language-server: $schema=../../schemas/sim-scenario.schema.json
# The paper's first experiment (Fusaro et al. 2021, Sec. IV, Fig. 11, 13a): nobody is in the cell,
# rho = 1. The robot starts next to the shelves, so gear1 is the first task; while it carries gear1
# to the box another task becomes the closest and the plan is re-ordered.
#
#   costbt run trees/paper/experiment.xml --backend sim --scenario trees/paper/autonomous.scenario.yaml --trace out/autonomous.jsonl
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
robot: {start: [2.4, 0.6, 0.8], speed: 0.5, pick_time: 3, place_time: 3}
box: [1.0, 0.0, 0.8]
