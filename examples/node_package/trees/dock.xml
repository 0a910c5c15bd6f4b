<?xml version="1.0" encoding="UTF-8"?>
<!--
  Dock when the battery runs low, with the nodes of costbt-example-nodes (no <TreeNodesModel>:
  their ports come from the Python package). Run it with the package installed, as README.md shows.
  The battery is at 15 %: BatteryOk fails, so the robot finds the charger, drives to it while the
  charge stays above 5 % (checked at 2 Hz, not on every tick), and docks.
-->
<root BTCPP_format="4" main_tree_to_execute="DockWhenLow">
  <BehaviorTree ID="DockWhenLow">
    <Sequence name="mission">
      <!-- On the robot a battery driver writes this entry; here the tree starts with a low charge. -->
      <Script name="low_battery" code="battery_level := 0.15"/>
      <Fallback name="charged_enough">
        <BatteryOk name="battery_ok" level="{battery_level}" min_level="0.2"/>
        <Sequence name="recharge">
          <DetectObject name="find_charger" label="charger" pose="{charger_pose}"/>
          <ReactiveSequence name="drive_to_charger">
            <RateController name="at_2hz" hz="2">
              <BatteryOk name="battery_not_critical" min_level="0.05"/>
            </RateController>
            <NavigateTo name="navigate" goal="{charger_pose}" speed="1.25"/>
          </ReactiveSequence>
          <Dock name="dock" station="charger" duration="1.5"/>
        </Sequence>
      </Fallback>
    </Sequence>
  </BehaviorTree>
</root>
