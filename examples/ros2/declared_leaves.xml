<?xml version="1.0" encoding="UTF-8"?>
<!-- ROS 2 leaves declared in the document: no Python for an action client, a service client,
     a publisher and a subscriber (docs/ros2-leaves.md). The .yaml and .cbt files beside this one
     hold the same document in the other two syntaxes. -->
<root BTCPP_format="4" main_tree_to_execute="GoToKitchen" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="GoToKitchen">
    <Sequence>
      <BatteryOk percentage="{battery}"/>
      <Say text="going to the kitchen"/>
      <RetryUntilSuccessful num_attempts="2">
        <Fallback>
          <NavigateToPose x="2.0" y="1.5" error_code="{nav_error}" distance_remaining="{left}"/>
          <!-- recovery: reset the robot's state, then let the retry try again -->
          <Sequence>
            <Reset message="{reset_message}"/>
            <AlwaysFailure/>
          </Sequence>
        </Fallback>
      </RetryUntilSuccessful>
      <Say text="arrived"/>
    </Sequence>
  </BehaviorTree>
  <TreeNodesModel>
    <Condition ID="BatteryOk">
      <output_port name="percentage" type="BT::AnyTypeAllowed">the message field percentage</output_port>
      <input_port name="topic_name" type="std::string" default="/battery_state">the topic name</input_port>
    </Condition>
    <Action ID="NavigateToPose">
      <input_port name="x" type="BT::AnyTypeAllowed">sets the goal field pose.pose.position.x</input_port>
      <input_port name="y" type="BT::AnyTypeAllowed">sets the goal field pose.pose.position.y</input_port>
      <input_port name="frame" type="BT::AnyTypeAllowed" default="map">sets the goal field pose.header.frame_id</input_port>
      <output_port name="error_code" type="BT::AnyTypeAllowed">the result field error_code</output_port>
      <output_port name="distance_remaining" type="BT::AnyTypeAllowed">the feedback field distance_remaining</output_port>
      <output_port name="recoveries" type="BT::AnyTypeAllowed">the feedback field number_of_recoveries</output_port>
      <input_port name="action_name" type="std::string" default="navigate_to_pose">the action name</input_port>
    </Action>
    <Action ID="Reset">
      <output_port name="message" type="BT::AnyTypeAllowed">the response field message</output_port>
      <input_port name="service_name" type="std::string" default="reset">the service name</input_port>
    </Action>
    <Action ID="Say">
      <input_port name="text" type="BT::AnyTypeAllowed">sets the message field data</input_port>
      <input_port name="topic_name" type="std::string" default="/chatter">the topic name</input_port>
    </Action>
  </TreeNodesModel>
  <costbt:RosInterfaces path="interfaces" distro="jazzy"/>
  <costbt:RosNodes>
    <!-- Nav2's navigator: a goal from the x, y and frame ports, the error code and feedback to the blackboard -->
    <costbt:Action ID="NavigateToPose" action_name="navigate_to_pose" type="nav2_msgs/action/NavigateToPose" description="drive to a pose on the map" server_timeout="5" accept_timeout="5" result_timeout="120" cancel_timeout="2">
      <costbt:Input port="x" field="pose.pose.position.x"/>
      <costbt:Input port="y" field="pose.pose.position.y"/>
      <costbt:Input port="frame" field="pose.header.frame_id" default="map"/>
      <costbt:Output port="error_code" field="error_code"/>
      <costbt:Feedback port="distance_remaining" field="distance_remaining"/>
      <costbt:Feedback port="recoveries" field="number_of_recoveries"/>
    </costbt:Action>
    <!-- a std_srvs Trigger: SUCCESS when the response says success -->
    <costbt:Service ID="Reset" service_name="reset" type="std_srvs/srv/Trigger" timeout="2" success_field="success">
      <costbt:Output port="message" field="message"/>
    </costbt:Service>
    <costbt:Publisher ID="Say" topic_name="/chatter" type="std_msgs/msg/String" qos="default">
      <costbt:Input port="text" field="data"/>
    </costbt:Publisher>
    <!-- a condition: SUCCESS when a battery message at most 2 s old says the battery is present -->
    <costbt:Subscriber ID="BatteryOk" topic_name="/battery_state" type="sensor_msgs/msg/BatteryState" qos="sensor_data" max_age="2" success_field="present">
      <costbt:Output port="percentage" field="percentage"/>
    </costbt:Subscriber>
  </costbt:RosNodes>
</root>
