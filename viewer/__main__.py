"""`viewer` / `python -m viewer`: the command line. Imports stay lazy so start-up is quick."""

from viewer.cli import main

if __name__ == "__main__":
    raise SystemExit(main())
