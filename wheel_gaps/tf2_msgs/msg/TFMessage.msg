# The transforms of one moment (tf2's /tf and /tf_static topics).
geometry_msgs/TransformStamped[] transforms
