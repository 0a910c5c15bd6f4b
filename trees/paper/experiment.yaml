comments: ["\n  The experiment of Fusaro et al. (Humanoids 2021), Fig. 10: MOCA boxes four parts of an electric\n  motor (gear1, gear2, rotor, stator) while a worker may walk in and take tasks from a phone.\n\n  Each task is a ReactiveFallback: \"is the human doing it?\" first, else keep running the\n  Pick-and-Place subtree until it succeeds (the paper's KeepRunningUntilSuccess). The\n  SequenceCosts root ticks the pending task with the least cost, re-ordered every tick.\n\n  Positions, weights and durations are NOT in the paper: they are plausible values chosen for\n  this file (metres in the cell frame, z = height; kg; seconds). gear1 and the stator are on the\n  shelf (x = 2), the rotor and gear2 on the table (x = 0), the box between them. In the sim\n  backend (trees/paper/autonomous.scenario.yaml, cooperative.scenario.yaml; the layout is drawn\n  in examples/README.md) this cell gives the paper's two plans of Fig. 13.\n  Weights: rho = 1 until the worker is detected, then eta = .51, rho = .49, xi = .6, upsilon = 0.\n"]
BTCPP_format: '4'
main_tree_to_execute: Boxing
trees:
- ID: Boxing
  root:
    SequenceCosts:
      name: boxing
      tasks: gear1;gear2;rotor;stator
      children:
      - ReactiveFallback:
          name: gear1
          children:
          - IsHumanDoing: {name: human_does_gear1, task: gear1}
          - KeepRunningUntilSuccess:
              children:
              - SubTree: {ID: PickAndPlace, name: pp_gear1, object: gear1}
      - ReactiveFallback:
          name: gear2
          children:
          - IsHumanDoing: {name: human_does_gear2, task: gear2}
          - KeepRunningUntilSuccess:
              children:
              - SubTree: {ID: PickAndPlace, name: pp_gear2, object: gear2}
      - ReactiveFallback:
          name: rotor
          children:
          - IsHumanDoing: {name: human_does_rotor, task: rotor}
          - KeepRunningUntilSuccess:
              children:
              - SubTree: {ID: PickAndPlace, name: pp_rotor, object: rotor}
      - ReactiveFallback:
          name: stator
          children:
          - IsHumanDoing: {name: human_does_stator, task: stator}
          - KeepRunningUntilSuccess:
              children:
              - SubTree: {ID: PickAndPlace, name: pp_stator, object: stator}
- comments: [' Fig. 10b: the Pick-and-Place subtree, one instance per object. ']
  ID: PickAndPlace
  root:
    Sequence:
      children:
      - MoveTo: {name: approach, target: '{object}'}
      - Pick: {object: '{object}'}
      - MoveTo: {name: to_box, target: box}
      - Place: {object: '{object}'}
comments_before_models: [' Description of Node Models (used by Groot) ']
models:
- kind: condition
  ID: IsHumanDoing
  ports:
  - {name: task, direction: input, type: 'std::string', description: the task the worker may have taken}
- kind: action
  ID: MoveTo
  ports:
  - {name: target, direction: input, type: 'std::string', description: task id or named location}
- kind: action
  ID: Pick
  ports:
  - {name: object, direction: input, type: 'std::string', description: task id of the object}
- kind: action
  ID: Place
  ports:
  - {name: object, direction: input, type: 'std::string', description: task id of the object}
- kind: subtree
  ID: PickAndPlace
  ports:
  - {name: object, direction: input}
tasks:
- id: gear1
  position: [2, 1, 1.5]
  weight: 0.5
  duration: 20
  mean_duration: {robot: 24, human: 15}
  horizontal: moderate
  twist: false
  lifts_per_minute: 1
  hours_per_day: 2
  agents: [robot, human]
- id: gear2
  position: [0, 1.4, 0.8]
  weight: 0.3
  duration: 20
  mean_duration: {robot: 22, human: 14}
  horizontal: close
  twist: false
  lifts_per_minute: 1
  hours_per_day: 2
  agents: [robot, human]
- id: rotor
  position: [0, 0.9, 0.8]
  weight: 1.5
  duration: 25
  mean_duration: {robot: 30, human: 18}
  horizontal: close
  twist: false
  lifts_per_minute: 1
  hours_per_day: 2
  agents: [robot, human]
- id: stator
  position: [2, 1.6, 0.4]
  weight: 3.5
  duration: 25
  mean_duration: {robot: 28, human: 22}
  horizontal: far
  twist: true
  lifts_per_minute: 1
  hours_per_day: 2
  agents: [robot, human]
cost_model:
  terms: [H, R, E, T]
  epsilon: 0.001
  ergonomics: wisha
  duration_agent: robot
schedule:
  rules:
  - {name: worker in the cell, when: human_present, eta: 0.51, rho: 0.49, xi: 0.6, upsilon: 0}
  default: {name: robot alone, eta: 0, rho: 1, xi: 0, upsilon: 0}
