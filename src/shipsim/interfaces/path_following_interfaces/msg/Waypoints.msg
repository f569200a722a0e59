PositionsXY position
float32[] velocity [3.0, 3.5, 4.0, 4.5, 5.0]
