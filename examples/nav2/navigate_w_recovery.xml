<?xml version="1.0" encoding="UTF-8"?>
<!--
  Nav2's "navigate to pose with replanning and recovery" tree, run by costbt against Nav2's own
  servers (or examples/nav2/fake_nav2.py): replan at 1 Hz while following the path; when planning
  fails, clear the global costmap and plan once more; when following fails, clear the local costmap
  and follow once more; when the pipeline still fails, a recovery (clear both costmaps, spin, wait,
  back up: one per attempt, in turn) and the pipeline again, up to six times.

  The control nodes (RecoveryNode, PipelineSequence, RateController, RoundRobin, GoalUpdated) come
  from the node package beside this file, nav2_nodes.py (README.md has the command). The leaves
  are Nav2's actions and service, declared below (costbt:RosNodes): their ports map Nav2's port
  names to the fields of nav2_msgs (interfaces/, Nav2 Humble's fields). The goal, a
  geometry_msgs/PoseStamped, is the blackboard entry "goal" (goal.scenario.yaml sets it before the
  first tick).
-->
<root BTCPP_format="4" main_tree_to_execute="MainTree" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="MainTree">
    <RecoveryNode number_of_retries="6" name="NavigateRecovery">
      <PipelineSequence name="NavigateWithReplanning">
        <RateController hz="1.0">
          <RecoveryNode number_of_retries="1" name="ComputePathToPose">
            <ComputePathToPose goal="{goal}" path="{path}" planner_id="GridBased"/>
            <ClearEntireCostmap name="ClearGlobalCostmap-Context" service_name="global_costmap/clear_entirely_global_costmap"/>
          </RecoveryNode>
        </RateController>
        <RecoveryNode number_of_retries="1" name="FollowPath">
          <FollowPath path="{path}" controller_id="FollowPath" distance_to_goal="{distance_to_goal}"/>
          <ClearEntireCostmap name="ClearLocalCostmap-Context" service_name="local_costmap/clear_entirely_local_costmap"/>
        </RecoveryNode>
      </PipelineSequence>
      <ReactiveFallback name="RecoveryFallback">
        <GoalUpdated/>
        <RoundRobin name="RecoveryActions">
          <Sequence name="ClearingActions">
            <ClearEntireCostmap name="ClearLocalCostmap-Subtree" service_name="local_costmap/clear_entirely_local_costmap"/>
            <ClearEntireCostmap name="ClearGlobalCostmap-Subtree" service_name="global_costmap/clear_entirely_global_costmap"/>
          </Sequence>
          <Spin spin_dist="1.57"/>
          <Wait wait_duration="5"/>
          <BackUp backup_dist="0.30" backup_speed="0.05"/>
        </RoundRobin>
      </ReactiveFallback>
    </RecoveryNode>
  </BehaviorTree>

  <!-- nav2_msgs from interfaces/ beside this file; the standard messages of ROS 2 Humble -->
  <costbt:RosInterfaces path="interfaces" distro="humble"/>
  <costbt:RosNodes>
    <!-- the planner server: a whole PoseStamped goal in, a whole nav_msgs/Path out -->
    <costbt:Action ID="ComputePathToPose" action_name="compute_path_to_pose" type="nav2_msgs/action/ComputePathToPose"
                   description="plan a path to the goal (Nav2's planner server)" server_timeout="5" result_timeout="30">
      <costbt:Input port="goal" field="goal"/>
      <costbt:Input port="planner_id" field="planner_id" default=""/>
      <costbt:Output port="path" field="path"/>
    </costbt:Action>
    <!-- the controller server: follows the path; its feedback's distance to the goal to the blackboard -->
    <costbt:Action ID="FollowPath" action_name="follow_path" type="nav2_msgs/action/FollowPath"
                   description="follow a path (Nav2's controller server)" server_timeout="5">
      <costbt:Input port="path" field="path"/>
      <costbt:Input port="controller_id" field="controller_id" default=""/>
      <costbt:Input port="goal_checker_id" field="goal_checker_id" default=""/>
      <costbt:Feedback port="distance_to_goal" field="distance_to_goal"/>
      <costbt:Feedback port="speed" field="speed"/>
    </costbt:Action>
    <!-- the costmaps' clearing service; each use names its costmap with service_name -->
    <costbt:Service ID="ClearEntireCostmap" service_name="global_costmap/clear_entirely_global_costmap"
                    type="nav2_msgs/srv/ClearEntireCostmap" description="clear a costmap entirely" timeout="5"/>
    <!-- the behavior server's recoveries, with Nav2's port names and defaults -->
    <costbt:Action ID="Spin" action_name="spin" type="nav2_msgs/action/Spin" description="spin in place" server_timeout="5">
      <costbt:Input port="spin_dist" field="target_yaw" default="1.57"/>
      <costbt:Input port="time_allowance" field="time_allowance.sec" default="10"/>
    </costbt:Action>
    <costbt:Action ID="Wait" action_name="wait" type="nav2_msgs/action/Wait" description="wait in place" server_timeout="5">
      <costbt:Input port="wait_duration" field="time.sec" default="1"/>
    </costbt:Action>
    <costbt:Action ID="BackUp" action_name="backup" type="nav2_msgs/action/BackUp" description="drive backwards" server_timeout="5">
      <costbt:Input port="backup_dist" field="target.x" default="0.15"/>
      <costbt:Input port="backup_speed" field="speed" default="0.025"/>
      <costbt:Input port="time_allowance" field="time_allowance.sec" default="10"/>
    </costbt:Action>
  </costbt:RosNodes>
</root>
