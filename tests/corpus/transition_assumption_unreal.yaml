# Corner: a transition assumption that does not help (singleton goal). y' is
# forced to !x', so the goal state x & y never occurs after the first step.
# The environment keeps its promise (x changes infinitely often) simply by
# toggling x, and the system cannot make it fail: unrealizable in both modes.
env_vars:
  x: bool
sys_vars:
  y: bool
env_prog:
  - "x' ^ x"
sys_safety:
  - "y' <-> !x'"
sys_prog:
  - "x & y"
