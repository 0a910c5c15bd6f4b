<?xml version="1.0" encoding="UTF-8"?>
<!--
  The simulation of Fusaro et al. (Humanoids 2021), Fig. 2-3: four tasks - the press and the
  laser cutter on the workbench, box1 and box2 on the shelf - and a worker who always does the
  laser cutter at the same instant.

  The paper tunes four weight settings; `weight_setting` on the blackboard picks one:
    1: duration only      (upsilon = 1)                     Fig. 4 / 6a
    2: ergonomics only    (xi = 1)                          Fig. 5 / 6b
    3: travel distances   (eta = .51, rho = .49)            Fig. 7 / 6c
    4: mixed              (eta = .51, rho = .49, xi = .6, upsilon = .35)   Fig. 8 / 6d
  Positions, weights and durations are NOT in the paper: values chosen for this file so that the
  four settings give four different robot plans in the sim, with the paper's narratives (Fig. 6;
  metres, z = height; kg; seconds). The layout (trees/paper/simulation-*.scenario.yaml and
  examples/README.md have the diagram and the plans): the workbench along y = 0 with the press
  (x = 0.5) and the laser cutter (x = 2.5); the shelf at x = 3.5 with box1 on its top shelf
  (1.6 m) at y = 0.4 and box2 on its bottom shelf (0.3 m) at y = 1.8; the worker's station next
  to the laser cutter. The robot's mean durations make box1 the fastest task, then the laser
  cutter, the press and box2.
-->
<root BTCPP_format="4" main_tree_to_execute="Simulation" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="Simulation">
    <SequenceCosts name="tasks" tasks="press;laser;box1;box2">
      <ReactiveFallback name="press">
        <IsHumanDoing name="human_does_press" task="press"/>
        <KeepRunningUntilSuccess><PickAndPlace name="do_press" task="press"/></KeepRunningUntilSuccess>
      </ReactiveFallback>
      <ReactiveFallback name="laser">
        <IsHumanDoing name="human_does_laser" task="laser"/>
        <KeepRunningUntilSuccess><PickAndPlace name="do_laser" task="laser"/></KeepRunningUntilSuccess>
      </ReactiveFallback>
      <ReactiveFallback name="box1">
        <IsHumanDoing name="human_does_box1" task="box1"/>
        <KeepRunningUntilSuccess><PickAndPlace name="do_box1" task="box1"/></KeepRunningUntilSuccess>
      </ReactiveFallback>
      <ReactiveFallback name="box2">
        <IsHumanDoing name="human_does_box2" task="box2"/>
        <KeepRunningUntilSuccess><PickAndPlace name="do_box2" task="box2"/></KeepRunningUntilSuccess>
      </ReactiveFallback>
    </SequenceCosts>
  </BehaviorTree>

  <costbt:Tasks>
    <costbt:Task id="press" position="0.5;0.0;0.95" weight="4.0" duration="30" mean_duration="robot:39;human:30"
                 horizontal="far" twist="false" lifts_per_minute="2" hours_per_day="2"/>
    <costbt:Task id="laser" position="2.5;0.0;0.95" weight="1.0" duration="30" mean_duration="robot:36;human:30"
                 horizontal="close" twist="false" lifts_per_minute="2" hours_per_day="2"/>
    <costbt:Task id="box1" position="3.5;0.4;1.60" weight="10.0" duration="20" mean_duration="robot:22;human:20"
                 horizontal="far" twist="false" lifts_per_minute="1" hours_per_day="2"/>
    <costbt:Task id="box2" position="3.5;1.8;0.30" weight="8.0" duration="20" mean_duration="robot:30;human:20"
                 horizontal="far" twist="true" lifts_per_minute="1" hours_per_day="2"/>
  </costbt:Tasks>
  <costbt:CostModel terms="H;R;E;T" epsilon="0.001" ergonomics="wisha"/>
  <costbt:WeightSchedule>
    <costbt:Rule name="duration only" when="weight_setting == 1" eta="0" rho="0" xi="0" upsilon="1"/>
    <costbt:Rule name="ergonomics only" when="weight_setting == 2" eta="0" rho="0" xi="1" upsilon="0"/>
    <costbt:Rule name="travel distances" when="weight_setting == 3" eta="0.51" rho="0.49" xi="0" upsilon="0"/>
    <costbt:Rule name="mixed" when="weight_setting == 4" eta="0.51" rho="0.49" xi="0.6" upsilon="0.35"/>
    <costbt:Default name="robot alone" eta="0" rho="1" xi="0" upsilon="0"/>
  </costbt:WeightSchedule>

  <!-- Description of Node Models (used by Groot) -->
  <TreeNodesModel>
    <Condition ID="IsHumanDoing">
      <input_port name="task" type="std::string">the task the worker may have taken</input_port>
    </Condition>
    <Action ID="PickAndPlace">
      <input_port name="task" type="std::string">the task to carry out</input_port>
    </Action>
    <Decorator ID="KeepRunningUntilSuccess"/>
    <Control ID="SequenceCosts">
      <input_port name="tasks" type="std::string">one task id per child, in child order, ';'-separated</input_port>
      <input_port name="costs" type="BT::Any" default="{task_costs}">map task id -&gt; cost</input_port>
      <input_port name="replan" type="bool" default="false">halt the running child when another is cheaper</input_port>
      <input_port name="hysteresis" type="double" default="0">how much cheaper another child must be to replan</input_port>
    </Control>
  </TreeNodesModel>
</root>
