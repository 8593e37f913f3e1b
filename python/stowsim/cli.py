"""The `stowsim` console command of a pip-installed package: runs the CLI binary the
package carries (stowsim/bin/stowsim, built by setup.py) with the same arguments, so
`stowsim generate ...` in a venv is the C++ CLI of docs/cli.md."""
import os
import sys


def main():
    binary = os.path.join(os.path.dirname(os.path.abspath(__file__)), "bin", "stowsim")
    if not os.access(binary, os.X_OK):
        sys.stderr.write(
            f"error: {binary}: file = (missing), the stowsim command of a pip-installed package "
            "runs this binary; reinstall with pip, or run build/apps/stowsim from a build\n")
        return 2
    os.execv(binary, [binary] + sys.argv[1:])
    return 1  # not reached


if __name__ == "__main__":
    sys.exit(main())
