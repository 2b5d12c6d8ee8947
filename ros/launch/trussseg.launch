<!-- trussseg_node with every parameter as an argument (trussseg_node -h describes them):
       source build/ros/setup.sh
       roslaunch trussseg trussseg.launch input:=/os1_cloud_node/points mode:=hybrid
     An argument left empty keeps the value of the parameter file (`params`, default
     config/sample.yaml, which holds every default); one given replaces it. Relative `config` and
     `model` paths are looked up in this package's directory (models/pointnet2-vnc works).
     Outputs: /trussseg/segmented (the input with a `pred` field) and /trussseg/structure. -->
<launch>
  <arg name="params" default="$(find trussseg)/config/sample.yaml" doc="a YAML file of the node's parameters"/>
  <arg name="input" default="" doc="PointCloud2 topic to segment"/>
  <arg name="method" default="" doc="analytical or learned"/>
  <arg name="mode" default="" doc="analytical mode: improved, hybrid, ratio, ..."/>
  <arg name="config" default="" doc="analytical YAML config file"/>
  <arg name="no_return" default="" doc="auto, nan or zero: which points are no returns"/>
  <arg name="pixel_shift_by_row" default="" doc="staggered Ouster clouds: the rows' column shifts as a YAML list, e.g. '[12, 4, -4, -12]'"/>
  <arg name="sensor_metadata" default="" doc="staggered Ouster clouds: the sensor's metadata JSON (its pixel_shift_by_row)"/>
  <arg name="model" default="" doc="learned model directory"/>
  <arg name="threshold" default="" doc="learned decision threshold: pr, roc or a value in [0, 1]"/>
  <arg name="device" default="" doc="learned inference device: cpu or cuda[:N]"/>
  <arg name="precision" default="" doc="learned matrix products: fp32 or bf16"/>
  <arg name="points" default="" doc="learned samples per scan (0: the model's own)"/>
  <arg name="votes" default="" doc="learned passes per scan (0: the model's own)"/>
  <arg name="rviz" default="false" doc="also start rviz with config/trussseg.rviz (the outputs, coloured by pred)"/>

  <node name="trussseg" pkg="trussseg" type="trussseg_node" output="screen" required="true">
    <!-- A new run's parameters replace every private one of an earlier run. -->
    <rosparam command="load" file="$(arg params)"/>
    <param name="input" value="$(arg input)" if="$(eval arg('input') != '')"/>
    <param name="method" value="$(arg method)" if="$(eval arg('method') != '')"/>
    <param name="mode" value="$(arg mode)" if="$(eval arg('mode') != '')"/>
    <param name="config" value="$(arg config)" if="$(eval arg('config') != '')"/>
    <param name="no_return" value="$(arg no_return)" if="$(eval arg('no_return') != '')"/>
    <rosparam param="pixel_shift_by_row" subst_value="true" if="$(eval arg('pixel_shift_by_row') != '')">$(arg pixel_shift_by_row)</rosparam>
    <param name="sensor_metadata" value="$(arg sensor_metadata)" if="$(eval arg('sensor_metadata') != '')"/>
    <param name="model" value="$(arg model)" if="$(eval arg('model') != '')"/>
    <param name="threshold" type="str" value="$(arg threshold)" if="$(eval arg('threshold') != '')"/>
    <param name="device" value="$(arg device)" if="$(eval arg('device') != '')"/>
    <param name="precision" value="$(arg precision)" if="$(eval arg('precision') != '')"/>
    <param name="points" type="int" value="$(arg points)" if="$(eval arg('points') != '')"/>
    <param name="votes" type="int" value="$(arg votes)" if="$(eval arg('votes') != '')"/>
  </node>
  <node if="$(arg rviz)" name="trussseg_rviz" pkg="rviz" type="rviz" args="-d $(find trussseg)/config/trussseg.rviz"/>
</launch>
