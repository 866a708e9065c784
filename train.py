"""Train a policy on a beam_env environment (not implemented yet)."""

import sys


def main() -> int:
    print("train.py: not implemented yet", file=sys.stderr)
    return 2


if __name__ == "__main__":
    sys.exit(main())
