"""``python -m analysis.post.report``: see :mod:`analysis.post.report.command`."""
import sys

from analysis.post.report.command import main

if __name__ == "__main__":
    sys.exit(main())
