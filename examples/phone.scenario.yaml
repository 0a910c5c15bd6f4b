# yaml-language-server: $schema=../schemas/sim-scenario.schema.json
# The cooperative experiment's cell (trees/paper/cooperative.scenario.yaml) with a worker who has no
# script: examples/phone_session.py tells the session when they enter and what they take.
period: 0.1
duration: 300
robot: {start: [0.5, 1.2, 0.8], speed: 0.5, pick_time: 3, place_time: 3}
box: [1.0, 0.0, 0.8]
workers:
  - id: worker
    speed: 1.2
    pick_time: 1.5
    place_time: 1.5
    enters_at: [-0.8, 1.0, 0.0]
