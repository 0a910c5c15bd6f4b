comments: [' A first tree: fetch an object while the cell is safe, retrying the grasp. ']
BTCPP_format: '4'
main_tree_to_execute: Fetch
trees:
- ID: Fetch
  root:
    ReactiveSequence:
      name: while_safe
      children:
      - IsCellSafe: {}
      - Sequence:
          name: fetch
          children:
          - Script: {code: 'attempts := 0'}
          - MoveTo: {goal: '{object_pose}'}
          - RetryUntilSuccessful:
              num_attempts: '3'
              children:
              - Grasp: {_onFailure: attempts += 1}
          - SubTree: {ID: Deliver, target: '{box_pose}'}
- ID: Deliver
  root:
    Sequence:
      children:
      - MoveTo: {goal: '{target}'}
      - Place: {}
comments_before_models: [' Description of Node Models (used by Groot) ']
models:
- {kind: condition, ID: IsCellSafe}
- kind: action
  ID: MoveTo
  ports:
  - {name: goal, direction: input, type: 'std::string', description: where to go}
- {kind: action, ID: Grasp}
- {kind: action, ID: Place}
- kind: subtree
  ID: Deliver
  ports:
  - {name: target, direction: input}
