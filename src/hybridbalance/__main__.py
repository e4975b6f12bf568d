"""``python -m hybridbalance`` entry point."""

from hybridbalance.cli import main

raise SystemExit(main())
