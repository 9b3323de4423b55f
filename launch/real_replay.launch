<!-- A real robot's recorded joint_states replayed live through the repair chain:
       rosbag play -> channel_dropper (drops torques, publishes truth) -> imputer_node -> repair_monitor
     roslaunch corimp real_replay.launch bag:=/path/franka_panda_gpmpc_pih_1.bag model_file:=/path/ctx_state.h5
     delayed (corimp_seq fitted with time view next_step, or corimp_ctx with context transition):
       roslaunch corimp real_replay.launch bag:=... model_file:=seq_next_step.h5 context_mode:=delayed
     The configs are the Franka Panda's (config/franka_*.yaml). The repaired messages carry their input's stamp,
     and the monitor pairs them with the truth by stamp, so sim_time:=true (rosbag play clock) scores alike.
     scripts/real_replay.sh fits the models on the other bags and prints the RMSE table. -->
<launch>
  <arg name="bag" doc="a bag with the robot's joint_states (the Franka's: /franka_state_controller/joint_states)"/>
  <arg name="model_file" doc="imputer model fitted on the robot's other bags (bag_to_hdf5 + impute_dataset)"/>
  <arg name="context_mode" default="model"
       doc="model (the mode the model was fitted for) | causal | delayed (rows one step late)"/>
  <arg name="topic" default="/franka_state_controller/joint_states" doc="the replayed JointState topic"/>
  <arg name="dropper_config" default="$(find corimp)/config/franka_dropper.yaml"/>
  <arg name="horizon" default="1000000"
       doc="steps of the dropper's mask; the converted bag's rows give its steps the drops corrupt_dataset gives the rows
            (a burst mask draws one dim's steps after the other's, so another horizon drops other steps of the second)"/>
  <arg name="imputer_config" default="$(find corimp)/config/franka_imputer.yaml"/>
  <arg name="queue_size" default="50"
       doc="imputer_node's input queue, over the robot config's: a replay scores every step, so a node descheduled
            for up to ~1 s catches up on each (on the robot a few are kept: a controller wants the newest)"/>
  <arg name="monitor_config" default="$(find corimp)/config/franka_monitor.yaml"/>
  <!-- the missing spec (config/dropper.yaml's keys): which dims, how -->
  <arg name="pattern" default="block" doc="block | entry | burst"/>
  <arg name="dim_list" default="[1, 3]" doc="0-based action dims (joints) to drop"/>
  <arg name="drop_rate" default="0.3"/>
  <arg name="mean_burst" default="10.0" doc="pattern burst: mean run length in steps"/>
  <arg name="seed" default="0"/>
  <arg name="delay" default="2.0" doc="seconds rosbag play waits after advertising, for the chain to connect"/>
  <arg name="play_rate" default="1.0" doc="rosbag play's rate factor"/>
  <arg name="sim_time" default="false" doc="true: /use_sim_time and rosbag play clock (the bag's 2023 time)"/>
  <arg name="monitor" default="true" doc="start repair_monitor (a rostest hosts its own)"/>
  <arg name="monitor_output" default="" doc="JSON (.json) or CSV file the monitor writes on shutdown"/>
  <arg name="print_period" default="5.0" doc="seconds between the monitor's tables"/>

  <param name="/use_sim_time" value="$(arg sim_time)"/>
  <arg name="clock_flag" value="$(eval '--clock' if str(sim_time).lower() == 'true' else '')"/>

  <node pkg="rosbag" type="play" name="player" output="screen" required="false"
        args="--quiet --delay $(arg delay) --rate $(arg play_rate) $(arg clock_flag) $(arg bag) --topics $(arg topic)"/>

  <node pkg="corimp" type="channel_dropper_node" name="channel_dropper" output="screen" required="true"
        clear_params="true">
    <rosparam command="load" file="$(arg dropper_config)"/>
    <param name="input_state_topic" value="$(arg topic)"/>
    <param name="pattern" value="$(arg pattern)"/>
    <rosparam param="dim_list" subst_value="true">$(arg dim_list)</rosparam>
    <param name="rate" value="$(arg drop_rate)"/>
    <param name="mean_burst" value="$(arg mean_burst)"/>
    <param name="seed" value="$(arg seed)"/>
    <param name="horizon" value="$(arg horizon)"/>
  </node>

  <node pkg="corimp" type="imputer_node" name="imputer_node" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(arg imputer_config)"/>
    <param name="model_file" value="$(arg model_file)"/>
    <param name="context_mode" value="$(arg context_mode)"/>
    <param name="queue_size" value="$(arg queue_size)" type="int"/>
  </node>

  <node if="$(arg monitor)" pkg="corimp" type="repair_monitor" name="repair_monitor" output="screen"
        clear_params="true">
    <rosparam command="load" file="$(arg monitor_config)"/>
    <param name="print_period" value="$(arg print_period)"/>
    <param name="output_file" value="$(arg monitor_output)"/>
  </node>
</launch>
