"""``python -m contact_rs.bound``: the bound's tables, its block of docs/robust-law.md and its
figure (see :func:`contact_rs.bound.report.main`)."""

from .report import main

main()
