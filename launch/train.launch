<!-- Offline training as ROS nodes: train_imputer_node fits an imputer on a dataset with dropped actions (the model
     imputer_node loads, and the repaired dataset), then train_agent_node trains an offline RL agent on the
     repaired data; or either stage alone. Progress of both goes out on /training_progress (corimp/TrainingProgress).
       roslaunch corimp train.launch dataset:=/data/gappy.hdf5 env:=hopper out_dir:=/data/runs/hopper
       roslaunch corimp train.launch stage:=agent dataset:=/data/repaired.hdf5 env:=hopper algo:=iql out_dir:=...
       roslaunch corimp train.launch stage:=imputer dataset:=/data/gappy.hdf5 env:=hopper method:=corimp_ctx ...
     corimp_ctx for imputer_node: context:=state for its context_mode causal, context:=transition for delayed.
     Outputs: <out_dir>/<method>.h5 and <out_dir>/repaired-<method>.hdf5 (imputer), <out_dir>/<algo>/ (the agent's
     run directory, as train_agent writes it). Every setting is in config/train.yaml; `overrides` names a file of
     the same layout holding only the keys you change. Ctrl-C stops the agent with a checkpoint; run again with
     resume:=true to continue. -->
<launch>
  <arg name="dataset" doc="D4RL-format HDF5 file: with dropped actions (stages both, imputer) or to train on (agent)"/>
  <arg name="env" default="" doc="halfcheetah | hopper | walker2d: the dataset's env (stages both and agent)"/>
  <arg name="out_dir" doc="directory for the model, the repaired dataset and the agent's run directory"/>
  <arg name="stage" default="both" doc="both (imputer, then agent on its repaired data) | imputer | agent"/>
  <arg name="algo" default="td3bc" doc="td3bc | iql (| sac: online, no dataset)"/>
  <arg name="method" default="corimp" doc="imputation method: corimp | corimp_ctx | corimp_seq | mean | zero | hold_last | interpolate | mice | knn"/>
  <arg name="context" default=""
       doc="corimp_ctx's context: state (imputer_node causal) | transition (delayed) | none; empty = the config's"/>
  <arg name="seed" default="" doc="seed of both jobs; empty = the config's"/>
  <arg name="steps" default="" doc="agent updates; empty = the config's"/>
  <arg name="resume" default="false" doc="continue the agent from out_dir/algo/checkpoint.h5"/>
  <arg name="wait_for_data" default="604800" doc="stage both: seconds the agent waits for the imputer's output"/>
  <arg name="training_required" default="true" doc="end the launch when the last training job ends"/>
  <arg name="config" default="$(find corimp)/config/train.yaml"/>
  <arg name="overrides" default="" doc="YAML file with imputer_training / agent_training keys that replace the config's"/>

  <arg name="run_imputer" value="$(eval stage in ('both', 'imputer'))"/>
  <arg name="run_agent" value="$(eval stage in ('both', 'agent'))"/>
  <arg name="model_file" value="$(arg out_dir)/$(arg method).h5"/>
  <arg name="repaired_file" value="$(arg out_dir)/repaired-$(arg method).hdf5"/>

  <!-- At the root, so the sections become the nodes' private params (clear_params clears them first). -->
  <rosparam command="load" file="$(arg config)"/>
  <rosparam if="$(eval overrides != '')" command="load" file="$(arg overrides)"/>

  <!-- required only alone: in stage both, its normal exit must not end the launch before the agent trains. -->
  <node if="$(arg run_imputer)" pkg="corimp" type="train_imputer_node" name="imputer_training" output="screen"
        required="$(eval training_required and stage == 'imputer')" clear_params="true">
    <param name="data" value="$(arg dataset)"/>
    <param name="method" value="$(arg method)"/>
    <param name="model_file" value="$(arg model_file)"/>
    <param name="repaired_file" value="$(arg repaired_file)"/>
    <param if="$(eval context != '')" name="context" value="$(arg context)"/>
    <param if="$(eval seed != '')" name="seed" value="$(arg seed)"/>
  </node>

  <node if="$(arg run_agent)" pkg="corimp" type="train_agent_node" name="agent_training" output="screen"
        required="$(arg training_required)" clear_params="true">
    <param name="algo" value="$(arg algo)"/>
    <param name="env" value="$(arg env)"/>
    <param name="data" value="$(eval repaired_file if stage == 'both' else dataset)"/>
    <param name="out_dir" value="$(arg out_dir)/$(arg algo)"/>
    <param name="resume" value="$(arg resume)"/>
    <param if="$(eval seed != '')" name="seed" value="$(arg seed)"/>
    <param if="$(eval steps != '')" name="steps" value="$(arg steps)"/>
    <param if="$(eval stage == 'both')" name="wait_for_data" value="$(arg wait_for_data)"/>
    <param if="$(eval stage == 'both')" name="wait_for_node" value="imputer_training"/>
  </node>
</launch>
