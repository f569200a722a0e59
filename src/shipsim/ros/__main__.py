"""``python -m shipsim.ros NODE [options]``: start one node (what ``shipsim node`` and the launcher run)."""

from shipsim.ros.runner import main

if __name__ == "__main__":
    raise SystemExit(main())
