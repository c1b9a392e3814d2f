"""`python -m dharm.cli` runs the `dharm` command."""

import sys

try:
    from dharm.cli import main
except KeyboardInterrupt:  # Ctrl-C while the command's modules load: nothing written yet
    print("dharm: interrupted", file=sys.stderr)
    sys.exit(130)

main()
