"""The BoB search-and-track strategy (pure) and the agent node."""
