"""sim: the physical side of epso-sim: MuJoCo scenes, controllers, trials, recordings."""
