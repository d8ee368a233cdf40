"""Steerable gaits and navigation on the CPG (docs/locomotion.md, "Steering and navigation").

- ``inputs``: the steering inputs (turn, speed) on a base gait's CPG parameters;
- ``world``: closed-loop batched episodes on a floor with obstacles;
- ``measure``: course, speed and turn rate of constant inputs (the steering map);
- ``optimize``: base gait, steering directions, map -> the steerable gait file;
- ``closed_loop``, ``to_targets``: directions and heading law searched by walking to targets;
- ``navigator``, ``navigate``: path planning (planner.floor_nav) and the heading feedback law;
- ``mirror``, ``directions``, ``direction_set``, ``direction_nav``: walking directions (base
  gaits mirrored or searched to walk their own ways) and the navigator that picks among them.
"""
