"""The BoB target policies (pure) and the target node."""
