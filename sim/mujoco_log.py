"""Keep MuJoCo's default log handler out of the user's working directory.

MuJoCo's default handler prints each warning ("Nan, Inf or huge value in CTRL ...") and appends it
to MUJOCO_LOG.TXT in the current directory, wherever a `roombots` command or the studio was
started. The console line stays (the studio's log and a command's stderr/stdout show it), the
file goes; a caller that counts warnings reads ``MjData.warning`` as before.
"""

from __future__ import annotations

import mujoco


def keep_log_out_of_cwd() -> None:
    """Turn off MuJoCo's MUJOCO_LOG.TXT (process-wide; forked children inherit it)."""
    config = mujoco.MjLogConfig.get()
    if config.logto_file:
        config.logto_file = False
        config.set()
