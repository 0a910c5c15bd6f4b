comments: ["\n  The simulation of Fusaro et al. (Humanoids 2021), Fig. 2-3: four tasks - the press and the\n  laser cutter on the workbench, box1 and box2 on the shelf - and a worker who always does the\n  laser cutter at the same instant.\n\n  The paper tunes four weight settings; `weight_setting` on the blackboard picks one:\n    1: duration only      (upsilon = 1)                     Fig. 4 / 6a\n    2: ergonomics only    (xi = 1)                          Fig. 5 / 6b\n    3: travel distances   (eta = .51, rho = .49)            Fig. 7 / 6c\n    4: mixed              (eta = .51, rho = .49, xi = .6, upsilon = .35)   Fig. 8 / 6d\n  Positions, weights and durations are NOT in the paper: values chosen for this file so that the\n  four settings give four different robot plans in the sim, with the paper's narratives (Fig. 6;\n  metres, z = height; kg; seconds). The layout (trees/paper/simulation-*.scenario.yaml and\n  examples/README.md have the diagram and the plans): the workbench along y = 0 with the press\n  (x = 0.5) and the laser cutter (x = 2.5); the shelf at x = 3.5 with box1 on its top shelf\n  (1.6 m) at y = 0.4 and box2 on its bottom shelf (0.3 m) at y = 1.8; the worker's station next\n  to the laser cutter. The robot's mean durations make box1 the fastest task, then the laser\n  cutter, the press and box2.\n"]
BTCPP_format: '4'
main_tree_to_execute: Simulation
trees:
- ID: Simulation
  root:
    SequenceCosts:
      name: tasks
      tasks: press;laser;box1;box2
      children:
      - ReactiveFallback:
          name: press
          children:
          - IsHumanDoing: {name: human_does_press, task: press}
          - KeepRunningUntilSuccess:
              children:
              - PickAndPlace: {name: do_press, task: press}
      - ReactiveFallback:
          name: laser
          children:
          - IsHumanDoing: {name: human_does_laser, task: laser}
          - KeepRunningUntilSuccess:
              children:
              - PickAndPlace: {name: do_laser, task: laser}
      - ReactiveFallback:
          name: box1
          children:
          - IsHumanDoing: {name: human_does_box1, task: box1}
          - KeepRunningUntilSuccess:
              children:
              - PickAndPlace: {name: do_box1, task: box1}
      - ReactiveFallback:
          name: box2
          children:
          - IsHumanDoing: {name: human_does_box2, task: box2}
          - KeepRunningUntilSuccess:
              children:
              - PickAndPlace: {name: do_box2, task: box2}
comments_before_models: [' Description of Node Models (used by Groot) ']
models:
- kind: condition
  ID: IsHumanDoing
  ports:
  - {name: task, direction: input, type: 'std::string', description: the task the worker may have taken}
- kind: action
  ID: PickAndPlace
  ports:
  - {name: task, direction: input, type: 'std::string', description: the task to carry out}
tasks:
- id: press
  position: [0.5, 0, 0.95]
  weight: 4
  duration: 30
  mean_duration: {robot: 39, human: 30}
  horizontal: far
  twist: false
  lifts_per_minute: 2
  hours_per_day: 2
- id: laser
  position: [2.5, 0, 0.95]
  weight: 1
  duration: 30
  mean_duration: {robot: 36, human: 30}
  horizontal: close
  twist: false
  lifts_per_minute: 2
  hours_per_day: 2
- id: box1
  position: [3.5, 0.4, 1.6]
  weight: 10
  duration: 20
  mean_duration: {robot: 22, human: 20}
  horizontal: far
  twist: false
  lifts_per_minute: 1
  hours_per_day: 2
- id: box2
  position: [3.5, 1.8, 0.3]
  weight: 8
  duration: 20
  mean_duration: {robot: 30, human: 20}
  horizontal: far
  twist: true
  lifts_per_minute: 1
  hours_per_day: 2
cost_model:
  terms: [H, R, E, T]
  epsilon: 0.001
  ergonomics: wisha
schedule:
  rules:
  - {name: duration only, when: weight_setting == 1, eta: 0, rho: 0, xi: 0, upsilon: 1}
  - {name: ergonomics only, when: weight_setting == 2, eta: 0, rho: 0, xi: 1, upsilon: 0}
  - {name: travel distances, when: weight_setting == 3, eta: 0.51, rho: 0.49, xi: 0, upsilon: 0}
  - {name: mixed, when: weight_setting == 4, eta: 0.51, rho: 0.49, xi: 0.6, upsilon: 0.35}
  default: {name: robot alone, eta: 0, rho: 1, xi: 0, upsilon: 0}
