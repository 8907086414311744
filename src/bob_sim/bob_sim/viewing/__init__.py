"""Seeing a fleet: frames assembled from the /swarm snapshots, the browser view's server and its page."""
