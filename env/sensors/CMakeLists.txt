# filled in by the sensors work
