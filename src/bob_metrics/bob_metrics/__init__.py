"""The BoB tracking metrics Xi and Theta (pure) and the metrics node."""
