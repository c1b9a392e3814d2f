"""`python -m dharm` runs the `dharm` command."""

from dharm.cli import main

main()
