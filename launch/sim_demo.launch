<!-- The whole live repair chain without a robot:
       sim_node -> channel_dropper (drops per dropper.yaml, publishes truth) -> imputer_node -> repair_monitor
     roslaunch corimp sim_demo.launch model_file:=/path/to/model.h5 [policy:=/path/to/policy.h5] [monitor_output:=/tmp/monitor.json]
     corimp_ctx, causal (fitted with impute_dataset, context state):
       roslaunch corimp sim_demo.launch model_file:=ctx_state.h5 policy:=... context_topic:=joint_states
     corimp_ctx, delayed (fitted with context transition; each row goes out one step late, when s_{t+1} arrives):
       roslaunch corimp sim_demo.launch model_file:=ctx_transition.h5 policy:=... context_topic:=joint_states context_mode:=delayed
     scripts/sim_demo.sh trains a model on the actor's rollouts and runs this for a fixed time. -->
<launch>
  <arg name="model_file" doc="imputer model trained on the sim's actions (scripts/sim_demo.sh makes one)"/>
  <arg name="sim_config" default="$(find corimp)/config/sim.yaml"/>
  <arg name="policy" default="" doc="sim_node's actor (a policy file or 'scripted'); empty = sim_config's"/>
  <arg name="dropper_config" default="$(find corimp)/config/dropper.yaml"/>
  <arg name="imputer_config" default="$(find corimp)/config/imputer.yaml"/>
  <arg name="context_topic" default="" doc="imputer_node's state context (joint_states for a corimp_ctx model)"/>
  <arg name="context_mode" default="model"
       doc="model (the mode the model was fitted for) | causal (it sees s_t) | delayed (s_t, s_{t+1}; rows one step late)"/>
  <arg name="monitor" default="true" doc="start repair_monitor (the rostest hosts its own)"/>
  <arg name="monitor_config" default="$(find corimp)/config/monitor.yaml"/>
  <arg name="monitor_output" default="" doc="JSON (.json) or CSV file the monitor writes on shutdown"/>
  <arg name="print_period" default="5.0" doc="seconds between the monitor's tables"/>

  <node pkg="corimp" type="sim_node" name="sim_node" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(arg sim_config)"/>
    <param if="$(eval policy != '')" name="policy" value="$(arg policy)"/>
  </node>

  <node pkg="corimp" type="channel_dropper_node" name="channel_dropper" output="screen" required="true"
        clear_params="true">
    <rosparam command="load" file="$(arg dropper_config)"/>
  </node>

  <node pkg="corimp" type="imputer_node" name="imputer_node" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(arg imputer_config)"/>
    <param name="model_file" value="$(arg model_file)"/>
    <param name="context_topic" value="$(arg context_topic)"/>
    <param name="context_mode" value="$(arg context_mode)"/>
  </node>

  <node if="$(arg monitor)" pkg="corimp" type="repair_monitor" name="repair_monitor" output="screen"
        clear_params="true">
    <rosparam command="load" file="$(arg monitor_config)"/>
    <param name="print_period" value="$(arg print_period)"/>
    <param name="output_file" value="$(arg monitor_output)"/>
  </node>
</launch>
