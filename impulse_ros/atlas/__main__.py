"""``python -m impulse_ros.atlas``: the same as ``impulse-atlas``."""
import sys

from .cli import main

if __name__ == '__main__':
    sys.exit(main())
