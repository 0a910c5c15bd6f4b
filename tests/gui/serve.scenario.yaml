# yaml-language-server: $schema=../../schemas/sim-scenario.schema.json
# The cell of trees/paper/cooperative.scenario.yaml (the paper's second experiment, Sec. IV) with
# the worker's decisions left to the page: the worker is outside until the presence switch says
# otherwise, and takes only the tasks pressed on the phone (no scripted intentions, no policy).
# `costbt serve`'s tests run this; try it by hand with
#
#   costbt serve trees/paper/experiment.xml --backend sim --scenario tests/gui/serve.scenario.yaml
period: 0.1
duration: 3600
seed: 0
robot: {start: [0.5, 1.2, 0.8], speed: 0.5, pick_time: 3, place_time: 3}
box: [1.0, 0.0, 0.8]
workers:
  - id: worker
    speed: 1.2
    pick_time: 1.5
    place_time: 1.5
    stature: 1.75
    enters_at: [-0.8, 1.0, 0.0]
