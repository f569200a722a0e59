"""The ROS 2 interfaces of the node graph, without DDS: what bags and nodes both need.

* :mod:`~shipsim.interfaces.msgdefs`: the ``.msg`` / ``.srv`` parser, the registry of every type (our package
  ``path_following_interfaces/``, shipped in this folder, plus the few foreign types) and the ``ros2msg``
  definition text a bag stores;
* :mod:`~shipsim.interfaces.hashes`: ROS 2's RIHS01 type hashes;
* :mod:`~shipsim.interfaces.cdr`: flat CDR codecs (one ``struct`` format per per-step message);
* :mod:`~shipsim.interfaces.topics`: the graph's topics, their types, and the time-series column of each
  message field (derived from :mod:`shipsim.signals`).

This package imports only the standard library, :mod:`shipsim.errors` and :mod:`shipsim.signals` (never
``cyclonedds``, nor ``shipsim.ros``, ``shipsim.record`` or anything built on them), so writing a bag does not load
the DDS binding; ``tests/test_layers.py`` checks it.
"""
