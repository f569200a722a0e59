# positions (earth-fixed reference frame)
float32 x 0.0
float32 y 0.0
# 1.57079632679 radians = 90 degrees
float32 theta 1.57079632679
