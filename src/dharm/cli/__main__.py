"""`python -m dharm.cli` runs the `dharm` command."""

from dharm.cli import main

main()
