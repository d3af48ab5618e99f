"""Merge demo files of one task recorded with different seeds (e.g. in parallel processes):

    python scripts/merge_demos.py OUT.hdf5 IN_s0.hdf5 IN_s1.hdf5 ...

(`policy.demonstrations.merge_demo_files`: the same task, observation spec, containers and
noise, no episode seed twice; demos renumbered in input order.)"""

from __future__ import annotations

import json
import sys

from policy.demonstrations import merge_demo_files


def main(argv: list[str]) -> int:
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    try:
        print(json.dumps(merge_demo_files(argv[2:], argv[1])))
    except (ValueError, OSError) as e:
        print(f"merge_demos: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
