"""``python -m pendviz`` runs the CLI."""

from .cli import main

main()
