"""Shared bits of the command-line tools."""

from __future__ import annotations

import argparse
import sys


class OneLineParser(argparse.ArgumentParser):
    """ArgumentParser whose errors are one line on stderr (no usage block), exit status 2."""

    def error(self, message):
        print(f'{self.prog}: error: {message}', file=sys.stderr)
        raise SystemExit(2)
