# filled in by the collision work
