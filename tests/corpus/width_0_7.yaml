# Corner: an integer that fills its bit width exactly (0..7 in three bits).
# y counts up by one and wraps from 7 to 0 only by the explicit second
# disjunct; the one goal state is y = 7 (no env vars: a singleton, so the
# decomposed solver runs). The counter reaches 7 every eight steps:
# realizable in both modes.
env_vars: {}
sys_vars:
  y: "0..7"
sys_safety:
  - "y' = y + 1 | (y = 7 & y' = 0)"
sys_prog:
  - "y = 7"
