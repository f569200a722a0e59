# 3DOF state of the craft
Position position
Velocity velocity
float32 time 0.0
