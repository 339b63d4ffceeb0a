"""Time-optimal planning within the robot's real limits (draft)."""
