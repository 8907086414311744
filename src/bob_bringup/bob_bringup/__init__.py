"""Launch files and RViz configuration of the BoB fleet (share/bob_bringup/launch, share/bob_bringup/rviz)."""
