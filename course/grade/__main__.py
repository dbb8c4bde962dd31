"""``python -m course.grade``: see :mod:`course.grading.batch`."""

import sys

from course.grading.batch import main

if __name__ == "__main__":
    sys.exit(main())
