"""The BoB topic contract (names, QoS, message conversions) and the shared counter-based random streams."""
