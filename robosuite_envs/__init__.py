"""Laboratory tasks on robosuite/MuJoCo with a chemistry-state ground truth.

Light to import: `robosuite_envs.chemistry` (the ground truth and outcome oracle) needs no
simulator; `robosuite_envs.tasks` registers the robosuite tasks; `robosuite_envs.catalog`
lists them with their experts. See docs/robosuite_envs.md.
"""

import logging
import os

ROBOSUITE_LOGGER = "robosuite_logs"
"""robosuite's own logger: its import-time notes (no private macro file, the GR1 mink IK) and
per-env INFO lines would otherwise reach every user's terminal."""


class _ErrorsOnly(logging.Filter):
    def filter(self, record: logging.LogRecord) -> bool:
        return record.levelno >= logging.ERROR


if not os.environ.get("LABGUARD_ROBOSUITE_LOGS"):  # set it (to anything) to see robosuite's notes
    logging.getLogger(ROBOSUITE_LOGGER).addFilter(_ErrorsOnly())
