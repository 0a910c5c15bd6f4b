# Dry-run of the simulation with the mixed weights (setting 4): the worker is in the cell and
# takes the laser cutter before tick 5 (claim) and finishes it before tick 9.
# Change weight_setting to 1, 2 or 3 to see the paper's other plans (Fig. 6a-c). The sim backend
# runs the same experiment in a simulated cell: trees/paper/simulation-*.scenario.yaml.
tick_mode: once
period_ms: 1000
blackboard:
  weight_setting: 4
  robot_position: [1.0, 1.0, 0.8]
  human_present: true
  human_position: [3.6, -0.9, 0.0]
  task_claims: {}
  tasks_done: []
leaves:
  IsHumanDoing: {kind: condition, returns: [FAILURE]}
  PickAndPlace: [RUNNING, RUNNING, SUCCESS]
events:
  - {before_tick: 5, set: {task_claims: {laser: human}}}
  - {before_tick: 9, set: {tasks_done: [laser], task_claims: {}}}
