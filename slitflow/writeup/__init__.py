"""The project's write-ups (``docs/reproduction.md``, ``docs/design.md``) rendered from the
committed archives.

A write-up is a Jinja template under ``docs/writeup/`` whose prose is written by hand and
whose numbers are expressions over the archives' tables (``sources``), formatted by the
filters of ``filters``; the larger tables are functions of ``tables``. ``build`` renders every
write-up and, in check mode, says which committed file differs from what the archives give, so
that a rerun that moves a number moves the text with it or the check fails.

    python -m slitflow.writeup            # rewrite docs/reproduction.md and docs/design.md
    python -m slitflow.writeup --check    # exit 1 when a committed write-up is stale
"""

from slitflow.writeup.build import WRITEUPS, check, render_all, write_all

__all__ = ["WRITEUPS", "check", "render_all", "write_all"]
