# The `vision` perception profile for robustness studies: the object's pose error between plan
# and scene is +-1.5 cm / +-15 deg (onboard vision) instead of the default motion-capture
# +-3 mm / +-3 deg. Every other field takes the simulator's defaults (`talon config show sim
# --file config/sim-vision.yaml`), which a test keeps equal to config/sim.yaml.
# Usage: talon eval init --fly --sim config/sim-vision.yaml ...
perception: vision
