# One reading of the scalar field (concentration, temperature, ...) taken by
# an agent's field sensor. No standard ROS type carries a scalar with its
# variance, hence this message.

# stamp: when the reading was taken; frame_id: the frame of the sensor.
std_msgs/Header header

# The measured field value psi_i, in the field's unit.
float64 value

# Variance of the reading, in the field's unit squared (0 if unknown).
float64 variance
