<?xml version="1.0"?>
<!-- A navigation tree in the style of Nav2's: replan at 1 Hz, follow the path, recover when stuck.
     Its action and condition types (ComputePathToPose, FollowPath, ClearEntireCostmap, …) are a
     navigation stack's, not costbt's: costbt validate accepts them with its allow-unknown option, one
     warning each, as BehaviorTree.CPP accepts unregistered nodes it is told to. -->
<root BTCPP_format="4" main_tree_to_execute="NavigateWithRecovery">
  <BehaviorTree ID="NavigateWithRecovery">
    <RecoveryNode number_of_retries="6" name="NavigateRecovery">
      <PipelineSequence name="NavigateWithReplanning">
        <RateController hz="1.0">
          <ComputePathToPose goal="{goal}" path="{path}" planner_id="GridBased"/>
        </RateController>
        <FollowPath path="{path}" controller_id="FollowPath"/>
      </PipelineSequence>
      <Sequence name="RecoveryActions">
        <ClearEntireCostmap name="ClearLocalCostmap" service_name="local_costmap/clear_entirely_local_costmap"/>
        <Spin spin_dist="1.57"/>
        <Wait wait_duration="5"/>
        <BackUp backup_dist="0.30" backup_speed="0.05"/>
      </Sequence>
    </RecoveryNode>
  </BehaviorTree>
</root>
