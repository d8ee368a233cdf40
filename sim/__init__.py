"""MuJoCo side of Roombots: the module models, gait evaluation, the physical assembly world."""

from sim.mujoco_log import keep_log_out_of_cwd

keep_log_out_of_cwd()
