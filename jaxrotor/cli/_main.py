"""The parser of every command and the entry point."""

from __future__ import annotations

import sys

from .._settings import OneLineParser, markdown_table
from ..errors import InputError, JaxrotorError
from . import bem, cp_surface, identify, modes, simulate, sweep

#: command name -> module with ``HELP``, ``SETTINGS``, ``add_arguments(parser)``, ``run(args)``
#: (and ``READS_TOML``, ``extra_markdown_rows()`` where it has them)
COMMANDS = {"simulate": simulate, "bem": bem, "cp-surface": cp_surface, "modes": modes, "identify": identify,
            "sweep": sweep}


def build_parser() -> OneLineParser:
    """The argument parser of every command (flags from the setting declarations).

    Returns:
        The parser, one sub-parser per command of :data:`COMMANDS`.
    """
    parser = OneLineParser(prog="jaxrotor", description="Differentiable aeroelastic rotor-blade solver (JAX)")
    sub = parser.add_subparsers(dest="command", required=True, parser_class=OneLineParser)
    for name, module in COMMANDS.items():
        p = sub.add_parser(name, help=module.HELP, description=module.HELP)
        module.add_arguments(p)
        p.set_defaults(run=module.run)
    return parser


def settings_markdown() -> str:
    """The settings table of every command, as in the README.

    Generated: the test suite checks that the README holds exactly this.

    Returns:
        The Markdown text, one table per command.
    """
    parts = []
    for name, module in COMMANDS.items():
        table = markdown_table(module.SETTINGS, toml=getattr(module, "READS_TOML", False))
        rows = getattr(module, "extra_markdown_rows", lambda: [])()
        parts.append(f"`jaxrotor {name}`:\n\n" + "\n".join([table, *rows]))
    return "\n\n".join(parts)


def main(argv: list[str] | None = None) -> int:
    """Entry point: parse the arguments and run the command.

    A project error prints one line on stderr.

    Args:
        argv: the arguments (default: ``sys.argv[1:]``).

    Returns:
        The exit status: 0 on success, 2 for bad input, 1 for a failed run.
    """
    args, unknown = build_parser().parse_known_args(argv)
    if unknown:  # reported by the command, whose flags they are not
        print(f"jaxrotor {args.command}: error: unrecognized arguments: {' '.join(unknown)} "
              f"(see jaxrotor {args.command} --help)", file=sys.stderr)
        return 2
    try:
        return args.run(args)
    except InputError as err:
        print(f"jaxrotor {args.command}: error: {err}", file=sys.stderr)
        return 2
    except JaxrotorError as err:
        print(f"jaxrotor {args.command}: error: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
