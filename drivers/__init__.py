"""Everything that touches the outside world, chosen by URL (``udp://``, ``serial://``, ...)."""
