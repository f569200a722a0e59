# velocities (craft-fixed reference frame)
float32 u 1.0
float32 v 0.0
float32 r 0.0
