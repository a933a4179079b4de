"""``python -m somass`` runs the same CLI as the ``somass`` console script."""
from somass.cli import main

if __name__ == "__main__":
    main()
