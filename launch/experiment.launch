<!-- An experiment grid as a ROS node: experiment_node runs what run_experiment runs (the same library, the same
     run folder), with corimp/ExperimentProgress on /experiment_progress (cells and steps done, running, failed,
     ETA, the step that just ended, done).
       roslaunch corimp experiment.launch config:=$(rospack find corimp)/config/experiment_quick.yaml out_dir:=/data/runs/quick
       roslaunch corimp experiment.launch config:=... out_dir:=/shared/paper backend:=slurm
       roslaunch corimp experiment.launch config:=... out_dir:=/data/runs/converged-s1 seeds:=[1]   (a shard)
       rostopic echo /experiment_progress
     Ctrl-C stops the running steps (trainings write their checkpoints); run again with resume:=true to continue.
     The report: scripts/experiment_report.py OUT_DIR. -->
<launch>
  <arg name="config" doc="experiment file (config/experiment_*.yaml)"/>
  <arg name="out_dir" doc="run folder: plan, cached datasets, agent runs, results.csv"/>
  <arg name="backend" default="local" doc="local (this machine) | slurm (sbatch --array on a cluster)"/>
  <arg name="jobs" default="0" doc="local: steps at once; 0 = one per core"/>
  <arg name="background" default="false" doc="local: steps at nice 19 in sessions of their own, beside other work"/>
  <arg name="resume" default="false" doc="continue the run in out_dir (finished steps kept, failed ones retried)"/>
  <arg name="seeds" default="[]" doc="only these of the grids' seeds, e.g. [3,4] (a shard); [] = every seed"/>
  <arg name="progress_period" default="10.0" doc="seconds between two progress messages while steps run"/>
  <arg name="required" default="true" doc="end the launch when the experiment ends"/>
  <arg name="node_config" default="$(find corimp)/config/experiment_node.yaml" doc="the node's params (commented)"/>

  <node pkg="corimp" type="experiment_node" name="experiment" output="screen" required="$(arg required)"
        clear_params="true">
    <rosparam command="load" file="$(arg node_config)"/>
    <param name="config" value="$(arg config)"/>
    <param name="out_dir" value="$(arg out_dir)"/>
    <param name="backend" value="$(arg backend)"/>
    <param name="jobs" value="$(arg jobs)"/>
    <param name="background" value="$(arg background)"/>
    <param name="resume" value="$(arg resume)"/>
    <rosparam param="seeds" subst_value="true">$(arg seeds)</rosparam>
    <param name="progress_period" value="$(arg progress_period)"/>
  </node>
</launch>
