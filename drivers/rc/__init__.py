"""RC receivers: SBUS and CRSF/ExpressLRS stream parsers, pyserial receivers, virtual twins.

Pick one by URL with :func:`drivers.rc.registry.open_rc_input` (``sbus:///dev/ttyAMA1``,
``crsf:///dev/ttyAMA2?baud=420000``, ``virtual+sbus://``, ``virtual+crsf://``).
"""
