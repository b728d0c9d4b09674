"""The `motorde` command line (installed as the package `motorde_cli`)."""
