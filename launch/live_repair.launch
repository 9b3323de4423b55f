<!-- imputer_node alone, in front of a real robot's effort controllers.
     roslaunch corimp live_repair.launch model_file:=/path/to/model.h5 [config:=/path/to/imputer.yaml] -->
<launch>
  <arg name="model_file" doc="imputer model written by impute_dataset --model-out"/>
  <arg name="config" default="$(find corimp)/config/imputer.yaml" doc="imputer_node parameters"/>

  <node pkg="corimp" type="imputer_node" name="imputer_node" output="screen" required="true" clear_params="true">
    <rosparam command="load" file="$(arg config)"/>
    <param name="model_file" value="$(arg model_file)"/>
  </node>
</launch>
