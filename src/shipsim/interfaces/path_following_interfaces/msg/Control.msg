# A set point from the guidance to a controller (monograph appendix F.1)
float32 desired_value 0.0
float32 distance_waypoints 707.0
int32 current_waypoint 1
