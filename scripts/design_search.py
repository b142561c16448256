#!/usr/bin/env python3
"""The design of the robust law for the project's own document, docs/robust-law.md: a thin
entry point to ``python -m contact_rs.design`` (the package ``contact_rs.design``), which
takes the same commands:

    python scripts/design_search.py search --write     # the seeded search (minutes)
    python scripts/design_search.py evaluate --check   # fail if docs/robust-law.md is stale

It also gives ``scripts/contact_bound.py`` the map points and the laws of the design.
"""

from __future__ import annotations

from contact_rs.design import ETA, MapPoint, at_point, configurations, map_points
from contact_rs.design.__main__ import main

__all__ = ["ETA", "MapPoint", "at_point", "configurations", "main", "map_points"]

if __name__ == "__main__":
    main()
