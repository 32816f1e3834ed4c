"""``python -m lincov ...``: the same command as the ``lincov`` console script."""
from lincov.cli import main

main()
