comments: [" ROS 2 leaves declared in the document: no Python for an action client, a service client,\n     a publisher and a subscriber (docs/ros2-leaves.md). The .yaml and .cbt files beside this one\n     hold the same document in the other two syntaxes. "]
BTCPP_format: '4'
main_tree_to_execute: GoToKitchen
trees:
- ID: GoToKitchen
  root:
    Sequence:
      children:
      - BatteryOk: {percentage: '{battery}'}
      - Say: {text: going to the kitchen}
      - RetryUntilSuccessful:
          num_attempts: '2'
          children:
          - Fallback:
              children:
              - NavigateToPose: {x: '2.0', y: '1.5', error_code: '{nav_error}', distance_remaining: '{left}'}
              - Sequence:
                  comments: [' recovery: reset the robot''s state, then let the retry try again ']
                  children:
                  - Reset: {message: '{reset_message}'}
                  - AlwaysFailure: {}
      - Say: {text: arrived}
ros_interfaces:
  path: [interfaces]
  distro: jazzy
ros_nodes:
- comments: [' Nav2''s navigator: a goal from the x, y and frame ports, the error code and feedback to the blackboard ']
  ID: NavigateToPose
  kind: action
  action_name: navigate_to_pose
  type: nav2_msgs/action/NavigateToPose
  description: drive to a pose on the map
  server_timeout: 5
  accept_timeout: 5
  result_timeout: 120
  cancel_timeout: 2
  ports:
  - {input: x, field: pose.pose.position.x}
  - {input: y, field: pose.pose.position.y}
  - {input: frame, field: pose.header.frame_id, default: map}
  - {output: error_code, field: error_code}
  - {feedback: distance_remaining, field: distance_remaining}
  - {feedback: recoveries, field: number_of_recoveries}
- comments: [' a std_srvs Trigger: SUCCESS when the response says success ']
  ID: Reset
  kind: service
  service_name: reset
  type: std_srvs/srv/Trigger
  timeout: 2
  success_field: success
  ports:
  - {output: message, field: message}
- ID: Say
  kind: publisher
  topic_name: /chatter
  type: std_msgs/msg/String
  qos: default
  ports:
  - {input: text, field: data}
- comments: [' a condition: SUCCESS when a battery message at most 2 s old says the battery is present ']
  ID: BatteryOk
  kind: subscriber
  topic_name: /battery_state
  type: sensor_msgs/msg/BatteryState
  qos: sensor_data
  max_age: 2
  success_field: present
  ports:
  - {output: percentage, field: percentage}
