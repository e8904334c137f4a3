"""The ``sb3-olpomdp`` command: ``train | enjoy | compare | tune | report | reproduce``.

``train`` and ``enjoy`` are rl-zoo3's own commands with ``olpomdp`` added to its algorithms (see
:mod:`sb3_olpomdp.harness.zoo.commands`); the other subcommands are this project's. Every subcommand lives in its
own module and is imported only when used, so ``sb3-olpomdp --help`` stays fast.

A :class:`~sb3_olpomdp.errors.UsageError` (bad input), or a file or folder the command cannot read or write,
is printed as one line and exits with status 2; Ctrl-C outside a sweep prints one line and exits with 130.
"""

from __future__ import annotations

import importlib
import sys
from collections.abc import Sequence

from sb3_olpomdp.errors import UsageError

#: subcommand -> (module, function taking the remaining argv and returning an exit code, one-line help)
SUBCOMMANDS: dict[str, tuple[str, str, str]] = {
    "train": ("sb3_olpomdp.harness.zoo.commands", "train_main", "rl-zoo3's train, with olpomdp among the algorithms"),
    "enjoy": ("sb3_olpomdp.harness.zoo.commands", "enjoy_main", "rl-zoo3's enjoy: show or record (--gif) an agent"),
    "compare": ("sb3_olpomdp.harness.run.compare", "compare_main", "run every (algo, seed) of a comparison spec"),
    "tune": ("sb3_olpomdp.harness.run.tune", "tune_main", "tune a suite's cells with rl-zoo3's optuna, one budget"),
    "report": ("sb3_olpomdp.harness.report.sweep", "report_main", "learning curves, convergence, rliable aggregates"),
    "reproduce": ("sb3_olpomdp.harness.run.reproduce_args", "reproduce_main", "the paper's Sec. 4 on the fused engine"),
}


def _usage() -> str:
    lines = ["usage: sb3-olpomdp {" + ",".join(SUBCOMMANDS) + "} ...", "", "subcommands:"]
    lines += [f"  {name:<10} {help_}" for name, (_, _, help_) in SUBCOMMANDS.items()]
    lines += ["", "Run 'sb3-olpomdp SUBCOMMAND --help' for the options of each."]
    return "\n".join(lines)


def main(argv: Sequence[str] | None = None) -> int:
    """Entry point of the ``sb3-olpomdp`` console script."""
    args = list(sys.argv[1:] if argv is None else argv)
    if not args or args[0] in ("-h", "--help"):
        print(_usage())
        return 0 if args else 2
    if args[0] == "--version":
        from sb3_olpomdp import __version__

        print(f"sb3-olpomdp {__version__}")
        return 0
    name, rest = args[0], args[1:]
    if name not in SUBCOMMANDS:
        print(f"sb3-olpomdp: error: unknown subcommand {name!r}; allowed: {', '.join(SUBCOMMANDS)}", file=sys.stderr)
        return 2
    module_name, func_name, _ = SUBCOMMANDS[name]
    try:
        func = getattr(importlib.import_module(module_name), func_name)
        return int(func(rest) or 0)
    except UsageError as err:
        print(f"sb3-olpomdp {name}: error: {err}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print(f"sb3-olpomdp {name}: interrupted", file=sys.stderr)
        return 130
    except (PermissionError, IsADirectoryError, NotADirectoryError, FileExistsError) as err:
        print(f"sb3-olpomdp {name}: error: cannot use {err.filename!r}: {err.strerror}", file=sys.stderr)
        return 2
    except ModuleNotFoundError as err:
        if err.name and not err.name.startswith("sb3_olpomdp"):
            print(
                f"sb3-olpomdp {name}: error: the optional dependency {err.name!r} is missing; "
                'install it with: pip install "sb3-olpomdp[all]"',
                file=sys.stderr,
            )
            return 2
        raise


if __name__ == "__main__":
    sys.exit(main())
