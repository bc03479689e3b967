"""The example tests run the studies of ``models/`` (user-facing scripts in the checkout, not part of the
package): only here is the checkout appended to sys.path, so that ``import models.studies...`` works."""

import sys

from helpers import REPO

if str(REPO) not in sys.path:
    sys.path.append(str(REPO))
