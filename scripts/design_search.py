#!/usr/bin/env python3
"""The design of the robust law for the project's own document, docs/robust-law.md: a thin
entry point to ``python -m contact_rs.design`` (the package ``contact_rs.design``), which
takes the same commands:

    python scripts/design_search.py search --write     # the seeded search (minutes)
    python scripts/design_search.py evaluate --check   # fail if docs/robust-law.md is stale
"""

from __future__ import annotations

from contact_rs.design.__main__ import main

if __name__ == "__main__":
    main()
