"""The viewer nodes: RViz markers and the browser view, from the /swarm snapshots."""
