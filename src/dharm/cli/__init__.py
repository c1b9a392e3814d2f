"""The `dharm` command: look at a model, run its kinematics, check it.

Errors print one line (``dharm: error: …``) and exit with code 2; no traceback, no box.
Each topic is one module that adds its commands to `app`; a new topic is a new module
imported below.
"""

from __future__ import annotations

import os
import sys
import warnings

from dharm.cli import bringup, check, kinematics, learn, models, singularity, viz  # noqa: F401  (register commands)
from dharm.cli._common import SHARED_NAMES, app, renamed
from dharm.errors import DharmError

__all__ = ["app", "main"]

#: Longest error line printed [characters]; the rest is cut.
MAX_MESSAGE = 600


def _one_line(text: str) -> str:
    text = " ".join(str(text).split())
    return text if len(text) <= MAX_MESSAGE else text[: MAX_MESSAGE - 1] + "…"


def _fail(message: str, code: int = 2):
    print(f"dharm: error: {_one_line(message)}", file=sys.stderr)
    sys.exit(code)


def _click_exceptions():
    # Recent Typer vendors its own copy of Click, whose exceptions are the ones raised;
    # older Typer uses Click itself.
    try:
        from typer._click import exceptions
    except ImportError:
        from click import exceptions
    return exceptions


def _show_warning(message, category, filename, lineno, file=None, line=None):
    # A warning is one line too, without the source line Python would print beside it.
    print(f"dharm: warning: {_one_line(message)}", file=sys.stderr)


def _usage(exc) -> str:
    # Click's "Usage: … Try '… --help'" box, as one line that names the command.
    click = _click_exceptions()
    ctx = exc.ctx
    where = ctx.command_path if ctx is not None else "dharm"
    message = exc.format_message()
    if isinstance(exc, click.MissingParameter) or isinstance(exc, click.BadParameter):
        message = message[0].lower() + message[1:]
    hint = f" (see `{where} --help`)" if ctx is not None else ""
    # "dharm: error: dharm fk: …" names the command; the top level needs no second "dharm:".
    head = f"{where}: " if ctx is not None and ctx.parent is not None else ""
    return f"{head}{message.rstrip('.')}{_what_came(exc)}{hint}"


def _what_came(exc) -> str:
    # Typer checks values with pydantic, whose message leaves out the value given
    # ("Input should be a valid integer"); the value is in the validation error.
    try:
        value = exc.__cause__.errors()[0]["input"]
    except (AttributeError, IndexError, KeyError, TypeError):
        return ""
    from dharm.checks import shown

    return f", got {shown(value)}"


def main(argv: list[str] | None = None) -> None:
    """Entry point of the `dharm` console script."""
    try:
        _main(argv)
    except KeyboardInterrupt:  # Ctrl-C while the command is being set up
        _interrupted()


def _interrupted():
    print("dharm: interrupted", file=sys.stderr)
    sys.exit(130)


def _main(argv: list[str] | None) -> None:
    import typer

    from dharm.kernels import notice

    notice.expect_command(sys.argv[1:] if argv is None else argv)
    click = _click_exceptions()
    warnings.showwarning = _show_warning
    command = typer.main.get_command(app)
    try:
        code = command.main(args=argv, prog_name="dharm", standalone_mode=False)
    except click.NoArgsIsHelpError as exc:  # `dharm` or `dharm fk` alone
        print(exc.ctx.get_help() if exc.ctx is not None else exc.format_message())
        sys.exit(0 if exc.ctx is None or exc.ctx.parent is None else 2)
    except click.UsageError as exc:
        _fail(_usage(exc))
    except click.ClickException as exc:
        _fail(exc.format_message(), exc.exit_code if exc.exit_code else 2)
    except (typer.Abort, KeyboardInterrupt):
        _interrupted()
    except DharmError as exc:
        _fail(renamed(str(exc), SHARED_NAMES))
    except BrokenPipeError:  # `dharm … | head`
        sys.exit(1)
    except Exception as exc:  # a bug in dharm: still one line, and how to see more
        print(
            f"dharm: internal error: {type(exc).__name__}: {_one_line(exc)} "
            "(set DHARM_DEBUG=1 for the traceback)",
            file=sys.stderr,
        )
        if os.environ.get("DHARM_DEBUG"):
            raise
        sys.exit(3)
    if code == 130:  # Ctrl-C: Typer turns it into exit code 130; files are whole or absent
        print("dharm: interrupted", file=sys.stderr)
    sys.exit(code if isinstance(code, int) else 0)


if __name__ == "__main__":
    main()
