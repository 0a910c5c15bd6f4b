<?xml version="1.0" encoding="UTF-8"?>
<!--
  The experiment of Fusaro et al. (Humanoids 2021), Fig. 10: MOCA boxes four parts of an electric
  motor (gear1, gear2, rotor, stator) while a worker may walk in and take tasks from a phone.

  Each task is a ReactiveFallback: "is the human doing it?" first, else keep running the
  Pick-and-Place subtree until it succeeds (the paper's KeepRunningUntilSuccess). The
  SequenceCosts root ticks the pending task with the least cost, re-ordered every tick.

  Positions, weights and durations are NOT in the paper: they are plausible values chosen for
  this file (metres in the cell frame, z = height; kg; seconds). gear1 and the stator are on the
  shelf (x = 2), the rotor and gear2 on the table (x = 0), the box between them. In the sim
  backend (trees/paper/autonomous.scenario.yaml, cooperative.scenario.yaml; the layout is drawn
  in examples/README.md) this cell gives the paper's two plans of Fig. 13.
  Weights: rho = 1 until the worker is detected, then eta = .51, rho = .49, xi = .6, upsilon = 0.
-->
<root BTCPP_format="4" main_tree_to_execute="Boxing" xmlns:costbt="https://costbt.dev/xml/1">
  <BehaviorTree ID="Boxing">
    <SequenceCosts name="boxing" tasks="gear1;gear2;rotor;stator">
      <ReactiveFallback name="gear1">
        <IsHumanDoing name="human_does_gear1" task="gear1"/>
        <KeepRunningUntilSuccess>
          <SubTree ID="PickAndPlace" name="pp_gear1" object="gear1"/>
        </KeepRunningUntilSuccess>
      </ReactiveFallback>
      <ReactiveFallback name="gear2">
        <IsHumanDoing name="human_does_gear2" task="gear2"/>
        <KeepRunningUntilSuccess>
          <SubTree ID="PickAndPlace" name="pp_gear2" object="gear2"/>
        </KeepRunningUntilSuccess>
      </ReactiveFallback>
      <ReactiveFallback name="rotor">
        <IsHumanDoing name="human_does_rotor" task="rotor"/>
        <KeepRunningUntilSuccess>
          <SubTree ID="PickAndPlace" name="pp_rotor" object="rotor"/>
        </KeepRunningUntilSuccess>
      </ReactiveFallback>
      <ReactiveFallback name="stator">
        <IsHumanDoing name="human_does_stator" task="stator"/>
        <KeepRunningUntilSuccess>
          <SubTree ID="PickAndPlace" name="pp_stator" object="stator"/>
        </KeepRunningUntilSuccess>
      </ReactiveFallback>
    </SequenceCosts>
  </BehaviorTree>

  <!-- Fig. 10b: the Pick-and-Place subtree, one instance per object. -->
  <BehaviorTree ID="PickAndPlace">
    <Sequence>
      <MoveTo name="approach" target="{object}"/>
      <Pick object="{object}"/>
      <MoveTo name="to_box" target="box"/>
      <Place object="{object}"/>
    </Sequence>
  </BehaviorTree>

  <costbt:Tasks>
    <costbt:Task id="gear1" position="2.0;1.0;1.50" weight="0.5" duration="20" mean_duration="robot:24;human:15"
                 horizontal="moderate" twist="false" lifts_per_minute="1" hours_per_day="2" agents="robot;human"/>
    <costbt:Task id="gear2" position="0.0;1.4;0.80" weight="0.3" duration="20" mean_duration="robot:22;human:14"
                 horizontal="close" twist="false" lifts_per_minute="1" hours_per_day="2" agents="robot;human"/>
    <costbt:Task id="rotor" position="0.0;0.9;0.80" weight="1.5" duration="25" mean_duration="robot:30;human:18"
                 horizontal="close" twist="false" lifts_per_minute="1" hours_per_day="2" agents="robot;human"/>
    <costbt:Task id="stator" position="2.0;1.6;0.40" weight="3.5" duration="25" mean_duration="robot:28;human:22"
                 horizontal="far" twist="true" lifts_per_minute="1" hours_per_day="2" agents="robot;human"/>
  </costbt:Tasks>
  <costbt:CostModel terms="H;R;E;T" epsilon="0.001" ergonomics="wisha" duration_agent="robot"/>
  <costbt:WeightSchedule>
    <costbt:Rule name="worker in the cell" when="human_present" eta="0.51" rho="0.49" xi="0.6" upsilon="0"/>
    <costbt:Default name="robot alone" eta="0" rho="1" xi="0" upsilon="0"/>
  </costbt:WeightSchedule>

  <!-- Description of Node Models (used by Groot) -->
  <TreeNodesModel>
    <Condition ID="IsHumanDoing">
      <input_port name="task" type="std::string">the task the worker may have taken</input_port>
    </Condition>
    <Action ID="MoveTo">
      <input_port name="target" type="std::string">task id or named location</input_port>
    </Action>
    <Action ID="Pick">
      <input_port name="object" type="std::string">task id of the object</input_port>
    </Action>
    <Action ID="Place">
      <input_port name="object" type="std::string">task id of the object</input_port>
    </Action>
    <SubTree ID="PickAndPlace">
      <input_port name="object"/>
    </SubTree>
    <Decorator ID="KeepRunningUntilSuccess"/>
    <Control ID="SequenceCosts">
      <input_port name="tasks" type="std::string">one task id per child, in child order, ';'-separated</input_port>
      <input_port name="costs" type="BT::Any" default="{task_costs}">map task id -&gt; cost</input_port>
      <input_port name="replan" type="bool" default="false">halt the running child when another is cheaper</input_port>
      <input_port name="hysteresis" type="double" default="0">how much cheaper another child must be to replan</input_port>
    </Control>
  </TreeNodesModel>
</root>
