"""``python -m mnav ARGS`` and the ``mnav`` console script: the mnav
command-line tool (``mnav run``, ``compare``, ``bench``, ``train``, ...),
the very program the C++ build installs, with the same arguments, output
and exit codes (docs/python.md, "Installing with pip")."""

import os
import sys


def tool_path() -> str:
    """The mnav executable this package belongs to: ``bin/mnav`` inside the
    installed package, or the build tree's ``bin/mnav`` beside ``python/``."""
    here = os.path.dirname(os.path.abspath(__file__))
    for candidate in (os.path.join(here, "bin", "mnav"), os.path.join(here, "..", "..", "bin", "mnav")):
        if os.access(candidate, os.X_OK):
            return os.path.normpath(candidate)
    raise FileNotFoundError(f"mnav: the mnav tool is not installed beside the package ({here})")


def main() -> None:
    """Replaces this process with the tool (its signals and exit status are the tool's own)."""
    try:
        path = tool_path()
    except FileNotFoundError as e:
        print(e, file=sys.stderr)
        sys.exit(2)
    sys.stdout.flush()
    sys.stderr.flush()
    os.execv(path, [path] + sys.argv[1:])


if __name__ == "__main__":
    main()
