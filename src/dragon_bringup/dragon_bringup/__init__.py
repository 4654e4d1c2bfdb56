"""Bench Dragon bring-up: the start script, its supervision of the nodes, and the main job."""
